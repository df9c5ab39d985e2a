"""Which law to fit: the families, the number of Fourier terms and p, searched and
compared by how well they explain measured t_n(β) for their number of parameters.

:func:`fit_limit` fits one family with given terms; :func:`search_limits` fits every
family asked for (the Fourier family with 1, 2, … terms until more stop helping) and
sorts the fits by the Bayesian information criterion

    BIC = n ln(rms²) + k ln n,

n data, k fitted parameters: a parameter more must lower the rms by a factor
exp(ln n / 2n) to be kept (4 % for 19 data). The rms is taken no lower than
:data:`~fefric.laws.fitting.EXACT` times the mean t_n, so that fits exact to rounding
tie and the one with fewer parameters wins. :func:`explained` says how much of the
data's variance a fit explains.
"""

import math
import sys
from dataclasses import dataclass

import numpy as np

from ..validate import MAX_FIT_TERMS
from .fitting import EXACT, LIMITS, LimitFit, distinct_directions, fit_limit

__all__ = ["ScoredFit", "search_limits", "explained", "information_criterion", "POOR_FIT"]

#: a fit explains little of the data below this fraction of its variance
POOR_FIT = 0.9
_PARAMETERS = {"elliptic": 2, "superelliptic": 3}


@dataclass(frozen=True)
class ScoredFit:
    """A :class:`~fefric.laws.fitting.LimitFit` with its number of fitted parameters
    and its information criterion (lower is better)."""

    fit: LimitFit
    parameters: int
    score: float


def information_criterion(rms, parameters, t_n):
    """BIC = n ln(max(rms, floor)²) + k ln n (module docstring).

    >>> t_n = np.full(19, 0.1)
    >>> information_criterion(1e-20, 3, t_n) == information_criterion(1e-17, 3, t_n)
    True
    """
    n = len(t_n)
    floor = max(EXACT * float(np.mean(np.abs(t_n))), sys.float_info.min)
    return 2.0 * n * math.log(max(rms, floor)) + parameters * math.log(n)


def explained(rms, t_n):
    """The fraction of the variance of ``t_n`` that a fit of this rms explains (1 for
    data without spread: any law that fits it explains all of it).

    >>> round(explained(0.0141, 0.0239 * np.array([1.0, -1.0])), 2)
    0.65
    """
    spread = float(np.std(t_n))
    if spread == 0.0:
        return 1.0
    return 1.0 - (rms / spread) ** 2


def _scored(fit, coefficients, p, t_n):
    k = coefficients + (1 if p is None or np.ndim(p) else 0)
    return ScoredFit(fit, k, information_criterion(fit.rms, k, t_n))


def _fourier_terms(beta, t_n, p):
    """The Fourier fits with 1, 2, … terms: more terms until the criterion has not
    improved for two in a row, the fit is exact, or the data has no directions left."""
    free_p = 1 if p is None or np.ndim(p) else 0
    largest = min(MAX_FIT_TERMS, distinct_directions(beta) - free_p)
    fits, best, since = [], math.inf, 0
    for terms in range(1, largest + 1):
        scored = _scored(fit_limit(beta, t_n, "fourier", terms, p), terms, p, t_n)
        fits.append(scored)
        exact = scored.fit.rms <= EXACT * float(np.mean(np.abs(t_n)))
        since = 0 if scored.score < best else since + 1
        best = min(best, scored.score)
        if exact or since == 2:
            break
    return fits


def search_limits(beta, t_n, families=LIMITS, terms=None, p=None):
    """Fit each family of ``families`` to t_n(β); the fits sorted best first.

    ``terms`` fixes the Fourier terms (a count or the list of harmonics); None searches
    them (module docstring). ``p`` as in :func:`~fefric.laws.fitting.fit_limit`.

    >>> beta = np.linspace(0.0, 0.5 * np.pi, 19)
    >>> from fefric.laws.fitting import limit_law
    >>> from fefric.laws.rule import point_rule
    >>> t_n = point_rule(limit_law("fourier", [0.1, 0.0, 0.035], 0.05), beta).t_n
    >>> best = search_limits(beta, t_n, ("fourier",))[0]
    >>> [round(a, 9) for a in best.fit.table["a"]], round(best.fit.table["p"], 9)
    ([0.1, 0.0, 0.035], 0.05)
    """
    fits = []
    for family in families:
        if family != "fourier":
            fit = fit_limit(beta, t_n, family, p=p)
            fits.append(_scored(fit, _PARAMETERS[family], p, t_n))
        elif terms is None:
            fits += _fourier_terms(beta, t_n, p)
        else:
            fit = fit_limit(beta, t_n, "fourier", terms, p)
            count = terms if isinstance(terms, int) else len(terms)
            fits.append(_scored(fit, count, p, t_n))
    return sorted(fits, key=lambda s: (s.score, s.parameters))
