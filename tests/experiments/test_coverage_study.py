"""The coverage study (`analysis.coverage`) measures what it says: Student's t is exact on
normal data (95 % within Monte Carlo error), the percentile bootstrap under-covers at 3 seeds,
and the same seed gives the same table."""

from __future__ import annotations

import numpy as np

from onlineq.experiments.analysis import coverage as cov


def test_student_t_covers_normal_data_at_its_nominal_level() -> None:
    got = cov.coverage(cov.SHAPES[0], 5, "Student t", replicates=2000)
    assert abs(got - 0.95) < 3 * np.sqrt(0.95 * 0.05 / 2000)  # three standard errors


def test_the_percentile_bootstrap_under_covers_at_three_seeds() -> None:
    got = cov.coverage(cov.SHAPES[0], 3, "percentile bootstrap (today's)", replicates=1000)
    assert 0.65 < got < 0.85  # about 75 %: the outside audit's figure


def test_the_shapes_have_the_stated_means() -> None:
    rng = np.random.default_rng(0)
    for shape in cov.SHAPES:
        x = shape.draw(rng, (200_000, 1))
        assert abs(x.mean() - shape.mean) < 0.01, shape.name


def test_the_study_is_reproducible() -> None:
    a = cov.coverage(cov.SHAPES[2], 5, "BCa bootstrap", replicates=300)
    b = cov.coverage(cov.SHAPES[2], 5, "BCa bootstrap", replicates=300)
    assert a == b
