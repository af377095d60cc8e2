"""Tests of the thread-limit bindings (native/python/bind_solver.cpp).

Inside an extension module the libraries it links (OpenBLAS, libgomp) are
not in the process's global symbol scope, so these controls must be found
in the loaded libraries themselves; which ones are loaded is read from
/proc/self/maps, independently of the C++ lookup.
"""
import pathlib

import pytest

import depict_native as dn


def loaded_library(prefix):
    """Whether a shared object whose file name starts with prefix is mapped."""
    maps = pathlib.Path("/proc/self/maps")
    if not maps.exists():
        pytest.skip("no /proc/self/maps to tell which libraries are loaded")
    return any(pathlib.Path(line.split()[-1]).name.startswith(prefix)
               for line in maps.read_text().splitlines() if "/" in line)


def test_blas_threads_are_found_from_the_extension_module():
    if not loaded_library("libopenblas"):
        pytest.skip("the loaded BLAS is not OpenBLAS (no thread control to find)")
    before = dn.blas_threads()
    assert before > 0
    try:
        assert dn.set_blas_threads(1)
        assert dn.blas_threads() == 1
        assert not dn.set_blas_threads(0)
        assert dn.blas_threads() == 1
    finally:
        dn.set_blas_threads(before)
    assert dn.blas_threads() == before


def test_openmp_limit_is_found_from_the_extension_module():
    if not loaded_library("libgomp"):
        pytest.skip("no libgomp loaded (CHOLMOD built without OpenMP)")
    assert dn.openmp_max_threads() > 0
