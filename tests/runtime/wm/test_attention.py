"""Eq. 1: the saturating linear monitoring period, scalar and vectorized."""

import numpy as np
import pytest

from ktdsl.grammar.params import Params
from ktdsl.runtime.attention import Monitoring

TABLE1 = Monitoring.from_params(Params())


@pytest.mark.parametrize(
    ("sigma", "period"),
    [(-1.0, 0.1), (0.0, 0.1), (2.0, 1.0), (5.0, 1.0), (1.0, 0.55), (0.5, 0.325), (1.5, 0.775)],
)
def test_eq1_at_and_between_saturation(sigma, period):
    assert TABLE1.period(sigma) == pytest.approx(period)
    assert TABLE1.periods(np.array([sigma]))[0] == pytest.approx(period)


def test_eq1_with_nonzero_r_min():
    m = Monitoring(lambda_min=0.2, lambda_max=0.8, r_min=0.5, r_max=1.5)
    assert m.alpha == pytest.approx(0.6) and m.beta == pytest.approx(-0.1)
    sigma = np.array([0.0, 0.5, 1.0, 1.5, 3.0])
    np.testing.assert_allclose(m.periods(sigma), [0.2, 0.2, 0.5, 0.8, 0.8])
    assert [m.period(s) for s in sigma] == pytest.approx(list(m.periods(sigma)))


def test_eq1_degenerate_range_is_a_step():
    m = Monitoring(lambda_min=0.1, lambda_max=1.0, r_min=1.0, r_max=1.0)
    np.testing.assert_allclose(m.periods(np.array([0.5, 1.0, 1.5])), [0.1, 0.1, 1.0])
    assert m.period(1.5) == 1.0
