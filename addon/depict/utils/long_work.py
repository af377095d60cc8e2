# SPDX-License-Identifier: GPL-3.0-or-later
"""Long work with progress: Esc or right-click cancels it and leaves the scene unchanged.

An operator with LongWork as a base writes its work as a generator,
``work(context, token)``, that yields where the user may cancel and returns
the operator's result set:

    def work(self, context, token):
        model = read(context.scene)                          # main thread: bpy reads
        result = yield long_work.native(lambda: builder.build(model, cancel=token), until=0.8)
        yield long_work.step(0.9, "Writing")                 # a checkpoint between bpy steps
        write(context.scene, result)                         # main thread, after the last yield
        return {'FINISHED'}

``native(call, until)`` runs ``call()`` on a worker thread (a native call
that releases the GIL and takes ``cancel=token``, a depict_native.CancelToken)
and sends its result back into the generator (or raises its error there);
the progress bar runs up to ``until`` as the token's progress (the native
side's fraction done) goes from 0 to 1. ``python(call, until)`` runs plain
Python the same way (JSON parsing): a cancel does not wait for it. The
worker never touches bpy. Everything the work writes to
Blender data comes after its last yield, on the main thread, so a cancel
(at any yield) leaves nothing behind; temporary data made before must be
removed in a ``finally`` (closing the generator runs it).

Invoked from the UI the operator runs modal on a timer: the progress bar
(``window_manager.progress_*``), the header and the status bar say what it
does ("Making one surface… Esc to cancel"); Esc or right-click cancels the
token, waits for the worker and ends CANCELLED (no undo step). Every other
input waits meanwhile, so nothing changes the scene under the work. In the
background and for EXEC calls (scripts, tests) the same generator runs to
the end synchronously: the same result.
"""

import threading

import bpy

from .. import native as native_core  # (native() below is a step)

# Seconds between the timer's looks at the worker.
POLL_INTERVAL = 0.05
# Inputs that pass to Blender while the work runs: they change nothing.
_PASS_THROUGH = {'TIMER', 'TIMER_REPORT', 'TIMERREGION', 'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE',
                 'WINDOW_DEACTIVATE', 'NONE'}
_CANCEL_KEYS = {'ESC', 'RIGHTMOUSE'}
# What the header and the status bar say while long work runs ("" otherwise).
_shown = ""


def shown():
    """The header and status text of the long work running now, "" when none runs."""
    return _shown


class Step:
    """A checkpoint of the work on the main thread: the bar shows ``fraction``; Esc may stop here."""

    def __init__(self, fraction, text=None):
        self.fraction, self.text = fraction, text


class Native(Step):
    """``call()`` on a worker thread; the bar runs from where it is to ``until`` with the token's progress."""

    waited_for = True  # a cancel waits for it: it stops at its next check of the token

    def __init__(self, call, until, text=None):
        super().__init__(until, text)
        self.call = call


class Python(Native):
    """Plain Python (no bpy) on a worker thread: a cancel does not wait for it, it ends alone
    and its result is dropped."""

    waited_for = False


def step(fraction, text=None):
    return Step(fraction, text)


def native(call, until, text=None):
    return Native(call, until, text)


def python(call, until, text=None):
    return Python(call, until, text)


def new_token():
    core = native_core.load()
    return core.CancelToken() if core is not None else None


class _Progress:
    """The progress bar, header and status text of one run (what exists in the context)."""

    def __init__(self, context, title):
        self.wm = context.window_manager
        self.area = context.area
        self.workspace = getattr(context, "workspace", None)
        self.title, self.doing = title, ""
        self.wm.progress_begin(0, 100)
        self.show(0.0)

    def show(self, fraction, doing=None):
        """Show, as "Making one surface… 40%, blending the junctions. Esc to cancel"."""
        global _shown
        if doing:
            self.doing = doing[:1].lower() + doing[1:]
        fraction = min(max(fraction, 0.0), 1.0)
        self.wm.progress_update(int(100 * fraction))
        message = _shown = (f"{self.title}… {100 * fraction:.0f}%" + (f", {self.doing}" if self.doing else "")
                            + ". Esc to cancel")
        if self.area is not None:
            self.area.header_text_set(message)
        if self.workspace is not None and hasattr(self.workspace, "status_text_set"):
            self.workspace.status_text_set(message)

    def end(self):
        global _shown
        _shown = ""
        self.wm.progress_end()
        if self.area is not None:
            self.area.header_text_set(None)
        if self.workspace is not None and hasattr(self.workspace, "status_text_set"):
            self.workspace.status_text_set(None)


def run_to_end(work, window_manager=None):
    """Drive a work generator synchronously; returns what it returns. A worker call's error is
    raised inside the generator, as in the modal run. With a window manager, Blender's progress
    counter (0-100) shows its steps."""
    value = error = None
    if window_manager is not None:
        window_manager.progress_begin(0, 100)
    try:
        while True:
            item = work.send(value) if error is None else work.throw(error)
            value = error = None
            if isinstance(item, Native):
                try:
                    value = item.call()
                except Exception as failure:  # noqa: BLE001 (handed to the generator)
                    error = failure
            if window_manager is not None:
                window_manager.progress_update(int(100 * item.fraction))
    except StopIteration as stop:
        return stop.value
    finally:
        work.close()
        if window_manager is not None:
            window_manager.progress_end()


class LongWork:
    """Mix-in of an operator whose ``work(context, token)`` may take seconds (see the module).

    ``long_work_text`` says what it does in the status bar ("Making one surface").
    """

    long_work_text = "Working"

    def execute(self, context):
        return run_to_end(self.work(context, new_token()), context.window_manager)

    def invoke(self, context, event):
        return self.start(context)

    def start(self, context):
        """Run the work modal (a window) or to the end (the background)."""
        token = new_token()
        if token is None or bpy.app.background or context.window is None:
            return self.execute(context)  # (without the native core: its one message)
        self._token = token
        self._work = self.work(context, self._token)
        self._worker = self._outcome = None
        self._from = 0.0
        self._progress = _Progress(context, self.long_work_text)
        self._timer = None
        status = self._advance(context, None)  # up to the first step: a refusal ends here
        if status == {'RUNNING_MODAL'}:
            self._timer = context.window_manager.event_timer_add(POLL_INTERVAL, window=context.window)
            context.window_manager.modal_handler_add(self)
        return status

    def modal(self, context, event):
        if event.type in _CANCEL_KEYS and event.value == 'PRESS':
            self._stop(context)
            self.report({'INFO'}, f"{self.long_work_text}: cancelled, nothing changed")
            return {'CANCELLED'}
        if event.type == 'TIMER':
            if self._worker is None:
                return self._advance(context, None)  # the next step, after a turn of the event loop
            if self._worker.is_alive():
                self._progress.show(self._from + (self._item.fraction - self._from) * self._token.progress)
                return {'RUNNING_MODAL'}
            self._worker = None
            self._from = self._item.fraction
            return self._advance(context, tuple(self._outcome))
        return {'PASS_THROUGH'} if event.type in _PASS_THROUGH else {'RUNNING_MODAL'}

    def cancel(self, context):
        """Blender ends the operator (a file loaded, the window closed): stop like Esc."""
        self._stop(context)

    def _advance(self, context, outcome):
        """Resume the generator on the main thread, with ``outcome`` (the last native call's
        ("value", v) or ("error", e)), up to its next yield; finish at its end."""
        try:
            if outcome is not None and outcome[0] == "error":
                item = self._work.throw(outcome[1])
            else:
                item = self._work.send(outcome[1] if outcome is not None else None)
        except StopIteration as stop:
            self._end(context)
            return stop.value
        except BaseException:
            self._end(context)
            raise
        if isinstance(item, Native):
            self._start_worker(item)
        else:
            self._from = item.fraction
            self._progress.show(item.fraction, item.text)
        return {'RUNNING_MODAL'}

    def _start_worker(self, item):
        self._item = item
        self._progress.show(self._from, item.text)
        self._token.reset()
        outcome = self._outcome = []  # the worker's own list: it may outlive a cancelled operator

        def run():
            try:
                outcome.extend(("value", item.call()))
            except BaseException as error:  # handed to the generator on the main thread
                outcome.extend(("error", error))
        self._worker = threading.Thread(target=run, name="depict long work", daemon=True)
        self._worker.start()

    def _stop(self, context):
        if self._token is not None:
            self._token.cancel()
        if self._worker is not None and self._item.waited_for:
            self._worker.join()  # the native call stops at its next loop point
        self._worker = None
        self._work.close()  # its finally blocks remove what it made meanwhile
        self._end(context)

    def _end(self, context):
        if getattr(self, "_timer", None) is not None:
            context.window_manager.event_timer_remove(self._timer)
            self._timer = None
        if getattr(self, "_progress", None) is not None:
            self._progress.end()
            self._progress = None
