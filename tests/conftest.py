"""The ``slow`` marker, put on the tests that take about 10 s or more each (measured with
``pytest --durations`` on a loaded 2-core machine; BENCHMARKS.md has no figures of tests).
``pytest -m "not slow"`` skips them (``make test`` runs them on the C kernels and skips them
on the numpy kernels). They are listed here, by file, rather than decorated in place, so
that one place says which tests are slow and why; tests/test_package.py checks that every
name listed still exists."""

from __future__ import annotations

import pytest

#: file -> the test functions (every parametrization) that are slow, with their cost (alone
#: on the machine - with 2 pytest processes and other work beside them)
SLOW_TESTS: dict[str, tuple[str, ...]] = {
    "test_faults.py": ("test_reproduce_sigterm_in_the_mse_study_stops_at_once",),  # 8-18 s
    "test_inner_rigour.py": ("test_inner_boxes_are_feasible_exactly",),   # 21-50 s on numpy
    "test_vector.py": ("test_vector_paths_give_the_same_boxes",),         # 4-13 s per arm
    "test_tape.py": ("test_same_pavings_as_numpy",),                      # 6-17 s
}

#: file -> fixtures that are slow themselves: every test of that file using one is slow
SLOW_FIXTURES: dict[str, tuple[str, ...]] = {
    "test_reproduce.py": ("quick",),        # the whole quick reproduction, 9-25 s
}


def is_slow(item: pytest.Item) -> bool:
    name = getattr(item, "originalname", item.name)
    file = item.path.name
    return (name in SLOW_TESTS.get(file, ())
            or any(f in SLOW_FIXTURES.get(file, ()) for f in getattr(item, "fixturenames", ())))


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if is_slow(item):
            item.add_marker(pytest.mark.slow)
