"""The one verdict rule and its degenerate-case policy (issue 31, point 4): every module judges
through `verdicts.judge` / `verdicts.judge_noninferior`, so all-equal seeds, NaN bounds and too few
seeds get the same word everywhere; the findings' `judge` is the same function."""

from __future__ import annotations

import math

import numpy as np
import pytest

from onlineq.experiments.analysis import paper_findings, verdicts
from onlineq.experiments.analysis.stats import (
    MIN_JUDGED_SEEDS,
    Estimate,
    mean_diff_by_cell,
    mean_over_seeds,
    paired_diff,
    spread_by_cell,
)
from onlineq.experiments.analysis.verdicts import (
    HOLDS,
    HOLDS_BELOW_MARGIN,
    INCONCLUSIVE,
    NO_DIFFERENCE,
    NOT_JUDGED,
    REVERSED,
    REVERSED_BELOW_MARGIN,
    fails,
    holds,
    judge,
    judge_noninferior,
    judge_preregistered,
)

NAN = float("nan")


def test_seeds_that_all_agree_are_judged_on_their_zero_width_interval() -> None:
    same = paired_diff([0.2] * 6, [0.2] * 6)  # Δ = 0 on every seed
    assert (same.lo, same.hi, same.se) == (0.0, 0.0, 0.0)
    assert judge(same, ">", 0.002) == NO_DIFFERENCE
    up = paired_diff([0.9] * 5, [0.7] * 5)  # Δ = 0.2 on every seed
    assert judge(up, ">", 0.05) == HOLDS and judge(up, "<", 0.05) == REVERSED
    # a grid statistic whose seeds all agree: the same zero-width interval, the same policy
    grid = mean_diff_by_cell(np.full((3, 5), 0.9), np.full((3, 5), 0.7))
    assert grid.lo == pytest.approx(0.2) and grid.hi == pytest.approx(0.2)
    assert judge(grid, ">", 0.05) == judge(up, ">", 0.05)


@pytest.mark.parametrize(
    "e",
    [
        Estimate(0.3, NAN, NAN, 10),
        Estimate(0.3, 0.1, NAN, 10),
        Estimate(0.3, -math.inf, 0.5, 10),
        Estimate(NAN, 0.1, 0.5, 10),  # no value, whatever the bounds say
    ],
)
def test_nan_or_infinite_bounds_or_value_are_not_judged_by_either_judge(e: Estimate) -> None:
    assert judge(e, ">", 0.05) == NOT_JUDGED
    assert judge_noninferior(e, ">", 0.05) == NOT_JUDGED
    # the findings' judge is the same rule (it called NaN bounds "inconclusive" before)
    assert paper_findings.judge(e, 1, 0.05, 10) == NOT_JUDGED


def test_a_grid_without_an_interval_is_not_judged() -> None:
    lone = np.array([[*([NAN] * 9), 0.9], [0.1] * 10])  # one cell's only finite run
    e = spread_by_cell(lone)
    assert math.isfinite(e.value) and math.isnan(e.lo)
    assert judge(e, ">", 0.01) == NOT_JUDGED


def test_too_few_seeds_are_not_judged_and_the_minimum_is() -> None:
    x = [0.9, 1.0, 0.95, 0.97, 0.92, 0.99]
    few = mean_over_seeds(x[: MIN_JUDGED_SEEDS - 1])
    enough = mean_over_seeds(x[:MIN_JUDGED_SEEDS])
    assert judge(few, ">", 0.05) == NOT_JUDGED
    assert judge(enough, ">", 0.05) == HOLDS
    assert judge(few, ">", 0.05, min_seeds=3) == HOLDS  # the DQN baseline's own minimum
    # the findings count the seeds they were measured on, not more
    assert paper_findings.judge(enough, 1, 0.05, MIN_JUDGED_SEEDS - 1) == NOT_JUDGED
    assert paper_findings.judge(enough, 1, 0.05, 10) == HOLDS
    assert paper_findings.MIN_SEEDS == MIN_JUDGED_SEEDS


def test_the_words_are_read_by_holds_and_fails() -> None:
    assert holds(HOLDS) and not holds(INCONCLUSIVE) and not holds(NOT_JUDGED)
    assert fails(REVERSED) and fails(NO_DIFFERENCE) and fails(verdicts.DOES_NOT_HOLD)
    assert not fails(HOLDS) and not fails(INCONCLUSIVE) and not fails(NOT_JUDGED)


def test_bad_claims_and_margins_are_refused_with_the_field() -> None:
    e = Estimate(0.1, 0.0, 0.2, 10)
    with pytest.raises(ValueError, match=r"^claim = '>=': must be '>' or '<'$"):
        judge(e, ">=", 0.05)
    for bad in (-0.01, NAN):
        with pytest.raises(ValueError, match=r"^margin = .*: must be >= 0$"):
            judge_noninferior(e, ">", bad)


# -- the revised rule: practical size (issue 31, point 3) -----------------------------------------


@pytest.mark.parametrize(
    ("value", "lo", "hi", "claim", "want", "old"),
    [
        (0.10, 0.02, 0.18, ">", HOLDS, HOLDS),
        (0.05, 0.02, 0.08, ">", HOLDS, HOLDS),  # exactly the margin is enough
        (0.044, 0.033, 0.058, ">", HOLDS_BELOW_MARGIN, HOLDS),  # finding 4 at 10 seeds
        (0.003, 0.001, 0.005, ">", HOLDS_BELOW_MARGIN, HOLDS),  # inside [-m, m] yet above 0
        (-0.10, -0.18, -0.02, ">", REVERSED, REVERSED),
        (0.014, 0.003, 0.026, "<", REVERSED_BELOW_MARGIN, REVERSED),  # tabular Q(λ)
        (0.0, -0.03, 0.04, ">", NO_DIFFERENCE, NO_DIFFERENCE),
        (0.0, 0.0, 0.0, ">", NO_DIFFERENCE, NO_DIFFERENCE),  # all seeds agree on 0
        (0.02, -0.02, 0.12, ">", INCONCLUSIVE, INCONCLUSIVE),
        (-0.10, -0.18, -0.02, "<", HOLDS, HOLDS),
    ],
)
def test_holds_needs_the_interval_above_0_and_the_effect_at_least_the_margin(
    value: float, lo: float, hi: float, claim: str, want: str, old: str
) -> None:
    e = Estimate(value, lo, hi, 10)
    assert judge(e, claim, 0.05) == want
    assert judge_preregistered(e, claim, 0.05) == old


def test_below_the_margin_is_neither_holding_nor_failing_for_a_holds_but_fails_reversed() -> None:
    assert not holds(HOLDS_BELOW_MARGIN) and not fails(HOLDS_BELOW_MARGIN)
    assert fails(REVERSED_BELOW_MARGIN)


def test_the_findings_judge_applies_the_revised_rule() -> None:
    e = Estimate(0.044, 0.033, 0.058, 10)
    assert paper_findings.judge(e, 1, 0.05, 10) == HOLDS_BELOW_MARGIN


# -- families: Holm's adjustment (issue 31, point 2) ----------------------------------------------


def test_holm_is_statsmodels_step_down_over_the_finite_p_values() -> None:
    ps = [0.01, 0.04, NAN, 0.03, 0.005]
    # by hand: sorted 0.005, 0.01, 0.03, 0.04 over m = 4 -> 0.02, 0.03, 0.06, 0.06 (monotone)
    got = verdicts.holm(ps)
    assert got[0] == pytest.approx(0.03) and got[4] == pytest.approx(0.02)
    assert got[3] == pytest.approx(0.06) and got[1] == pytest.approx(0.06)
    assert math.isnan(got[2])
    assert verdicts.holm([]) == [] and math.isnan(verdicts.holm([NAN])[0])


def test_a_family_keeps_a_strong_finding_and_drops_a_borderline_one() -> None:
    rng = np.random.default_rng(2)
    strong = mean_over_seeds(0.3 + 0.01 * rng.standard_normal(10))
    base = rng.standard_normal(10)
    border = mean_over_seeds(0.08 + 0.1 * (base - base.mean()) / base.std(ddof=1))
    assert 0.01 < border.p_value() < 0.05  # holds alone, at its own 5 %
    nulls = [mean_over_seeds(0.1 * rng.standard_normal(10)) for _ in range(5)]
    fam = verdicts.judge_family(
        [verdicts.Claim(strong, ">", 0.05), verdicts.Claim(border, ">", 0.05)]
        + [verdicts.Claim(e, ">", 0.05) for e in nulls]
    )
    assert fam[0]["verdict"] == fam[0]["holm_verdict"] == HOLDS
    assert fam[1]["verdict"] == HOLDS and fam[1]["holm_verdict"] == INCONCLUSIVE
    assert fam[1]["p_holm"] > fam[1]["p"]
    # one claim alone is its own family: Holm changes nothing
    alone = verdicts.judge_family([verdicts.Claim(border, ">", 0.05)])[0]
    assert alone["holm_verdict"] == alone["verdict"] == HOLDS
    assert alone["p_holm"] == pytest.approx(alone["p"])


def test_rows_not_judged_take_no_part_in_the_family() -> None:
    x = np.random.default_rng(5).normal(0.3, 0.05, 10)
    fam = verdicts.judge_family(
        [
            verdicts.Claim(mean_over_seeds(x), ">", 0.05),
            verdicts.Claim(mean_over_seeds(x[:3]), ">", 0.05),  # 3 seeds: not judged
            verdicts.Claim(Estimate(0.3, NAN, NAN, 10), ">", 0.05),
        ]
    )
    assert [f["holm_verdict"] for f in fam] == [HOLDS, NOT_JUDGED, NOT_JUDGED]
    assert fam[0]["p_holm"] == pytest.approx(fam[0]["p"])  # a family of one judged row
    assert math.isnan(fam[1]["p"]) and math.isnan(fam[2]["p_holm"])


def test_non_inferiority_p_values_match_their_intervals_in_a_family() -> None:
    x = np.random.default_rng(6).normal(-1.0, 1.5, 10)
    e = mean_over_seeds(x)
    c = verdicts.Claim(e, ">", 3.0, noninferior=True)
    assert (c.p_value() < 0.05) == (e.lo > -3.0)
    assert c.verdict() == judge_noninferior(e, ">", 3.0)
    worse = verdicts.Claim(mean_over_seeds(x - 1.9), ">", 3.0, noninferior=True)
    fam = verdicts.judge_family([c, worse])
    assert fam[0]["holm_verdict"] in (HOLDS, INCONCLUSIVE)
    assert fam[0]["p_holm"] >= fam[0]["p"]


def test_a_studys_comparisons_are_one_family_with_holm_beside_each_verdict() -> None:
    from onlineq.experiments.analysis.grid_studies import (
        COMPARISON_HEADER,
        Comparison,
        comparison_rows,
    )

    rng = np.random.default_rng(9)
    base = rng.random((4, 10))
    # a gap of 0.08 (t = 3.16 over 10 seeds: p = 0.012 alone, above 0.05 after Holm over 10),
    # a constant one of 0.3 (p = 0), then 8 null ones
    z = rng.standard_normal(10)
    shift = 0.08 + 0.08 * (z - z.mean()) / z.std(ddof=1)
    arrays = {("b", "mcql"): {"success": base}, ("a", "mcql"): {"success": base + 0.3}}
    arrays[("s", "mcql")] = {"success": base + shift}
    comps = [
        Comparison("large", "a", "b", ("mcql",)),
        Comparison("small", "s", "b", ("mcql",)),
    ]
    for k in range(8):
        arrays[(f"n{k}", "mcql")] = {"success": base + 0.05 * rng.standard_normal((1, 10))}
        comps.append(Comparison(f"null {k}", f"n{k}", "b", ("mcql",)))
    rows, data, _ = comparison_rows(comps, arrays)
    assert len(COMPARISON_HEADER) == len(rows[0])
    assert data[0]["verdict"] == data[0]["holm_verdict"] == HOLDS
    ps = [d["p"] for d in data]
    assert [d["p_holm"] for d in data] == pytest.approx(verdicts.holm(ps))
    assert data[1]["p"] == pytest.approx(0.0116, abs=5e-4)
    assert data[1]["verdict"] == HOLDS and data[1]["holm_verdict"] == INCONCLUSIVE
    assert rows[1][-2:] == [HOLDS, f"**{INCONCLUSIVE}**"]  # a change, in bold beside it
    assert rows[0][-2:] == [HOLDS, HOLDS]


def test_the_old_names_of_the_judges_forward_with_a_warning() -> None:
    import onlineq.experiments.analysis.stats as stats

    for name in ("judge", "judge_noninferior"):
        with pytest.warns(DeprecationWarning, match=rf"stats\.{name} moved to .*verdicts\.{name}"):
            assert getattr(stats, name) is getattr(verdicts, name)
    with pytest.raises(AttributeError, match="no attribute 'judged'"):
        stats.judged  # noqa: B018
