"""Tests of depict_native.CancelToken and Cancelled (native/python/bind_common.cpp): long native
work runs with the GIL released on a worker thread, reports its progress and stops, with
Cancelled, once the token is cancelled from another thread.

The native behaviour (stops within one primitive or iteration, keeps the builder's cache) is
tested by native/tests/common/cancellation_test.cpp; these check the Python side of it.
"""
import threading

import numpy as np
import pytest

import depict_native as dn

an = dn.annotate


def cylinders(n):
    def cylinder(pid):
        y = 0.01 * pid
        spec = an.CylinderSpec(
            spine=an.resample_polyline(np.array([[0.0, y], [1.0, y + 0.3]]), 64),
            scale_handles=[an.ScaleHandle(t=0.0, scale=0.05), an.ScaleHandle(t=1.0, scale=0.05)],
            tilt_handles=[an.TiltHandle(t=0.0, angle=0.0), an.TiltHandle(t=1.0, angle=0.0)])
        return an.Primitive(id=pid, kind=an.PrimitiveKind.GENERALIZED_CYLINDER, cylinder=spec)
    return an.Model(primitives=[cylinder(i) for i in range(n)])


def test_cancelled_is_not_a_value_error():
    # The add-on catches ValueError for bad input: a cancel must not look like one.
    assert issubclass(dn.Cancelled, Exception) and not issubclass(dn.Cancelled, ValueError)
    token = dn.CancelToken()
    assert not token.cancelled and token.progress == 0.0
    token.progress = 2.0
    assert token.progress == 1.0
    token.cancel()
    assert token.cancelled
    token.reset()
    assert not token.cancelled and token.progress == 0.0


def test_a_cancelled_token_stops_every_long_call():
    token = dn.CancelToken()
    token.cancel()
    model = cylinders(2)
    with pytest.raises(dn.Cancelled):
        an.ModelBuilder().build(model, cancel=token)
    with pytest.raises(dn.Cancelled):
        an.build_model(model, cancel=token)
    with pytest.raises(dn.Cancelled):
        an.cylinder_surface(an.solve_cylinder(model.primitives[0].cylinder), cancel=token)
    V0, F0 = dn.icosphere(3)
    parts = [(np.ascontiguousarray(V0 - [0.6, 0.0, 0.0]), F0), (np.ascontiguousarray(V0 + [0.6, 0.0, 0.0]), F0)]
    with pytest.raises(dn.Cancelled):
        an.blend_junctions(parts[0][0], F0, parts, 0.3, 10, cancel=token)


def test_a_build_on_a_worker_thread_reports_progress_and_stops_when_cancelled():
    """The build releases the GIL: this thread watches its progress move while it runs."""
    n = 300
    model, token, builder = cylinders(n), dn.CancelToken(), an.ModelBuilder()
    outcome = {}

    def work():
        try:
            outcome["result"] = builder.build(model, cancel=token)
        except dn.Cancelled:
            outcome["cancelled"] = True
    worker = threading.Thread(target=work)
    worker.start()
    seen = set()
    while worker.is_alive() and token.progress < 0.2:
        seen.add(token.progress)
    token.cancel()
    at_cancel = token.progress
    worker.join()
    assert outcome == {"cancelled": True}, "the build ended before it was cancelled"
    assert len(seen) > 2, "no progress seen while the build ran: the GIL was held"
    assert token.progress <= at_cancel + 1.0 / n + 1e-12
    assert builder.cached_primitives == 0
    # The same token, reset, builds the same model as a call without one.
    token.reset()
    small = cylinders(3)
    np.testing.assert_array_equal(an.ModelBuilder().build(small, cancel=token).V, an.build_model(small).V)
    assert token.progress == 1.0
