# SPDX-License-Identifier: GPL-3.0-or-later
"""Operators that open a file browser, registered like any other operator.

Blender never registers an operator that the file browser runs: its handler
frees the operator after execute(), so F9 and the Adjust Last Operation
panel would show the operator run before it (and redoing that one would
undo this one's work). Blender 3.4 also pushes that operator's undo step
whatever execute() returns. So the file browser runs a twin instead: an
'INTERNAL' copy of the operator's properties and options without UNDO
(file_browser_twin), which pushes nothing and only hands the confirmed
properties on. The operator then runs as an ordinary call in the window,
area and region it was invoked from (an undoable call from a timer,
outside any operator): it does the work, pushes the one undo step, is
registered and opens its redo panel there.

Usage: put FileBrowserOperator first among an operator's bases and
register ``file_browser_twin(cls)`` with it.
"""

import textwrap

import bpy
from bpy_extras.io_utils import ExportHelper, ImportHelper

from . import long_work

# Seconds before the handed-over call runs: the next turn of Blender's event loop, once the
# file browser's window has closed.
_DELAY = 0.0


def _pointer(struct):
    return struct.as_pointer() if struct is not None else 0


def caller(window, area, region):
    """A context to call an operator in later, as pointers: Python references to screen data may
    outlive it, pointers are looked up again when the call runs."""
    return (_pointer(window), _pointer(area), _pointer(region))


def _caller(context):
    """The invoking context (caller())."""
    return caller(*(getattr(context, name, None) for name in ("window", "area", "region")))


def _find(caller):
    """{'window', 'area', 'region'} still alive for the pointers in caller (the ones gone are left out)."""
    window_ptr, area_ptr, region_ptr = caller
    found = {}
    for window in bpy.context.window_manager.windows:
        if window.as_pointer() != window_ptr:
            continue
        found["window"] = window
        for area in window.screen.areas:
            if area.as_pointer() != area_ptr:
                continue
            found["area"] = area
            region = next((r for r in area.regions if r.as_pointer() == region_ptr), None)
            if region is not None:
                found["region"] = region
    return found


def arguments(op):
    """The operator's properties that are set, as keyword arguments for calling it again."""
    props = op.properties
    args = {}
    for prop in props.bl_rna.properties:
        name = prop.identifier
        if name == "rna_type" or prop.type in {'COLLECTION', 'POINTER'} or not props.is_property_set(name):
            continue
        value = getattr(props, name)
        if getattr(prop, "is_array", False):
            value = tuple(value)
        args[name] = value
    return args


def _python_idname(idname):
    """'depict.add_texture' for 'DEPICT_OT_add_texture' (a registered operator's bl_idname) or itself."""
    if "_OT_" in idname:
        category, name = idname.split("_OT_", 1)
        return f"{category.lower()}.{name}"
    return idname


def call_registered(idname, args, caller=None):
    """Run operator ``idname`` ('depict.add_texture') with ``args`` as an undoable, registered
    call: from a timer or a script (not from inside another operator), it is the last operator
    of the redo stack afterwards. ``caller`` (from the invoke) gives its window, area and region.
    Returns the operator's result set."""
    category, name = _python_idname(idname).split(".")
    operator = getattr(getattr(bpy.ops, category), name)
    context = _find(caller) if caller is not None else {}
    # Long work (utils/long_work.py) runs modal in a window, with progress and Esc.
    modal = "window" in context and issubclass(getattr(bpy.types, f"{category.upper()}_OT_{name}", object),
                                               long_work.LongWork)
    global _handing_over
    try:
        _handing_over = modal
        with bpy.context.temp_override(**context):
            return operator('INVOKE_DEFAULT' if modal else 'EXEC_DEFAULT', True, **args)
    except RuntimeError as error:
        # A call from Python keeps the operator's reports to itself (they become this exception):
        # show the refusal where the user is, as Blender does for an operator's error.
        show_problem(operator.get_rna_type().name, str(error), context.get("window"))
        return {'CANCELLED'}
    finally:
        _handing_over = False


def show_problem(title, message, window):
    """A popup with the message of a failed call (Blender's 'Error: ...' prefixes dropped) in
    ``window``; printed as well (in the background there is no window)."""
    lines = []
    for line in message.splitlines():
        line = line.strip()
        for prefix in ("Error: ", "Warning: "):
            if line.startswith(prefix):
                line = line[len(prefix):]
        lines += textwrap.wrap(line, 80)
    print(f"Depict: {title}: " + " ".join(lines))
    if window is None or bpy.app.background or not lines:
        return

    def draw(menu, _context):
        for line in lines:
            menu.layout.label(text=line)

    with bpy.context.temp_override(window=window):
        bpy.context.window_manager.popup_menu(draw, title=title, icon='ERROR')


TWIN_SUFFIX = "_file"
# True while call_registered() invokes a confirmed long-work operator (not its file browser).
_handing_over = False


class FileBrowserOperator:
    """Mix-in: invoke opens the file browser through the operator's twin (file_browser_twin),
    with the properties given so far; the operator itself ends here (nothing to undo yet)."""

    def invoke(self, context, event):
        if _handing_over:  # the confirmed call of long work: its own invoke (modal)
            return super().invoke(context, event)
        category, name = _python_idname(self.bl_idname).split(".")
        twin = getattr(getattr(bpy.ops, category), name + TWIN_SUFFIX)
        twin('INVOKE_DEFAULT', **arguments(self))
        return {'CANCELLED'}


class _Twin:
    target = ""  # the operator's idname

    def invoke(self, context, event):
        self._caller = _caller(context)
        helper = getattr(super(), "invoke", None)  # ImportHelper / ExportHelper: default path, then the browser
        if helper is not None:
            return helper(context, event)
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        hand_over(self.target, arguments(self), getattr(self, "_caller", None))
        return {'FINISHED'}


def file_browser_twin(cls):
    """The operator class the file browser runs for ``cls``: 'depict.<name>_file', 'INTERNAL', without
    UNDO, with cls's properties, file helper (ImportHelper / ExportHelper), extension and draw()."""
    annotations = {}
    for klass in reversed(cls.__mro__):
        annotations.update(klass.__dict__.get("__annotations__", {}))
    helpers = tuple(h for h in (ImportHelper, ExportHelper) if issubclass(cls, h))
    category, name = cls.bl_idname.split(".")
    namespace = {
        "__annotations__": annotations,
        "__doc__": f"Pick the file for {cls.bl_label}",
        "bl_idname": f"{category}.{name}{TWIN_SUFFIX}",
        "bl_label": cls.bl_label,
        "bl_options": {'INTERNAL'},
        "target": cls.bl_idname,
    }
    for attribute in ("filename_ext", "check_extension", "draw"):
        if hasattr(cls, attribute):
            namespace[attribute] = getattr(cls, attribute)
    return type(f"{category.upper()}_OT_{name}{TWIN_SUFFIX}", (_Twin, bpy.types.Operator, *helpers), namespace)


# Confirmed file browsers waiting for their registered call: (idname, arguments, caller).
pending = []


def hand_over(idname, args, caller):
    """Schedule operator ``idname`` with ``args`` as a registered call in the invoking context."""
    pending.append((idname, args, caller))
    if not bpy.app.timers.is_registered(run_pending):
        bpy.app.timers.register(run_pending, first_interval=_DELAY)


def run_pending():
    """Make the calls hand_over() scheduled (a timer, once; tests call it directly)."""
    while pending:
        call_registered(*pending.pop(0))
    return None


def unregister():
    """Drop the calls still waiting (the add-on goes before the timer fires)."""
    pending.clear()
    if bpy.app.timers.is_registered(run_pending):
        bpy.app.timers.unregister(run_pending)
