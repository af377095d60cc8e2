# SPDX-License-Identifier: GPL-3.0-or-later
"""Images of direct texture placement: loading the user's picture (never
written) and each layer's mask, a packed float RGBA image whose alpha the
transparency airbrush lowers (thesis §1.3 "blending", §1.4).

A mask's pixels live in three places: the packed OpenEXR in the .blend (the
saved state, which undo restores), Blender's image buffer (what the
viewport and renders show) and, while a tool edits it, a NumPy copy that
the native airbrush writes into. Blender's undo restores the packed file
but not the buffer, so after undo the buffer is freed and Blender decodes
the packed state again (refresh_stale_masks).
"""

import os

import bpy
import numpy as np

# GPU textures are limited to 16384 texels a side; a larger image cannot be
# shown at all.
MAX_IMAGE_SIDE = 16384
DEFAULT_MASK_SIDE = 1024

# mask image name -> mask_token of the pixels in its buffer.
_loaded_tokens = {}


class ImageProblem(RuntimeError):
    """The picture cannot be used as a texture; the message says why."""


def load_image(filepath):
    """The user's image as a Blender image (reusing one already loaded).

    Raises ImageProblem for a missing file, a file Blender cannot decode or
    a picture larger than MAX_IMAGE_SIDE a side (the datablock is removed
    again). An image without alpha is fine: its alpha is 1.
    """
    path = bpy.path.abspath(filepath)
    if not filepath or not os.path.isfile(path):
        raise ImageProblem(f"No image file at '{filepath}'")
    existing = {image.name for image in bpy.data.images}
    try:
        image = bpy.data.images.load(path, check_existing=True)
    except RuntimeError as error:
        raise ImageProblem(f"Blender cannot read '{filepath}' as an image: {error}") from None
    created = image.name not in existing
    width, height = image.size[:]
    problem = None
    if width <= 0 or height <= 0 or not image.has_data:
        problem = f"Blender cannot read '{filepath}' as an image (unknown format or damaged file)"
    elif max(width, height) > MAX_IMAGE_SIDE:
        problem = (f"'{os.path.basename(path)}' is {width} x {height} pixels; textures are limited to "
                   f"{MAX_IMAGE_SIDE} pixels a side. Scale it down first")
    if problem:
        if created:
            bpy.data.images.remove(image)
        raise ImageProblem(problem)
    return image


def mask_size(image, longest=DEFAULT_MASK_SIDE):
    """(width, height) of a mask for ``image``: its shape, at most ``longest`` a side."""
    width, height = image.size[:]
    scale = min(1.0, longest / max(width, height))
    return max(1, round(width * scale)), max(1, round(height * scale))


def new_mask(name, width, height):
    """A packed float mask, opaque everywhere (alpha 1)."""
    mask = bpy.data.images.new(name, width, height, alpha=True, float_buffer=True)
    mask.colorspace_settings.name = 'Non-Color'
    mask.pixels.foreach_set(np.ones(width * height * 4, dtype=np.float32))
    pack_mask(mask)
    return mask


def pack_mask(mask, token=None):
    """Store the buffer's pixels in the .blend (OpenEXR keeps them float)."""
    mask.filepath_raw = "//" + bpy.path.clean_name(mask.name) + ".exr"
    mask.file_format = 'OPEN_EXR'
    mask.pack()
    if token is not None:
        _loaded_tokens[mask.name] = token


def read_pixels(image):
    """The image's pixels, float32 (height, width, 4), row 0 at the bottom."""
    width, height = image.size[:]
    buffer = np.empty(width * height * 4, dtype=np.float32)
    image.pixels.foreach_get(buffer)
    return buffer.reshape(height, width, 4)


def write_pixels(image, pixels):
    image.pixels.foreach_set(np.ascontiguousarray(pixels, dtype=np.float32).ravel())
    image.update()


def forget_buffer(mask, token):
    """Drop the buffer so Blender decodes the packed (saved) pixels again."""
    mask.buffers_free()
    _loaded_tokens[mask.name] = token


def mark_current(mask, token):
    """The buffer holds the packed pixels of state ``token``."""
    _loaded_tokens[mask.name] = token


def is_current(mask, token):
    return _loaded_tokens.get(mask.name) == token


def refresh_stale_masks():
    """After undo or redo: masks whose buffer is not their packed state reload it."""
    for mesh in bpy.data.meshes:
        settings = getattr(mesh, "depict_texture", None)
        if settings is None:
            continue
        for layer in settings.layers:
            if layer.mask is not None and not is_current(layer.mask, layer.mask_token):
                forget_buffer(layer.mask, layer.mask_token)


def forget_all():
    _loaded_tokens.clear()
