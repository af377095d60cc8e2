# SPDX-License-Identifier: GPL-3.0-or-later
"""One airbrush stroke (thesis §1.3 "blending"): the dabs of the mouse Blend
tool and of the touch airbrush, with the mask's upload throttled."""

FLUSH_EVERY = 4  # airbrush dabs between uploads of the mask to Blender's image


class AirbrushStroke:
    """One airbrush stroke's dabs, with the upload of the mask to Blender's
    image throttled (the whole-image upload is what is slow,
    docs/performance.md): the image is written after every ``flush_every``
    dabs that reached the mask and by finish(), so no dab is lost. The mouse
    Blend tool and the touch airbrush both paint through one."""

    def __init__(self, session, flush_every=FLUSH_EVERY):
        if flush_every < 1:
            raise ValueError(f"flush_every must be at least 1, got {flush_every}")
        self.session = session
        self.flush_every = flush_every
        self.dabs = 0             # dabs that visited texels
        self.uploads = 0          # mask uploads so far
        self._unshown = 0         # dabs since the last upload

    def dab(self, point, radius, flow, screen_triangle=None, centre=None):
        """LiveSession.airbrush_dab without the upload; returns its texel rectangle."""
        rect = self.session.airbrush_dab(point, radius, flow, screen_triangle=screen_triangle, centre=centre,
                                         write=False)
        if rect[0] < rect[2] and rect[1] < rect[3]:
            self.dabs += 1
            self._unshown += 1
            if self._unshown >= self.flush_every:
                self._upload()
        return rect

    def finish(self):
        """Show the dabs not uploaded yet (the stroke ends: release, Esc, commit)."""
        if self._unshown:
            self._upload()

    def _upload(self):
        self.session.flush_mask()
        self.uploads += 1
        self._unshown = 0
