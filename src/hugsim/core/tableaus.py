"""Explicit Runge-Kutta methods as data (:class:`~hugsim.core.records.Tableau`), for the one
integration driver :func:`hugsim.core.integrate.integrate`. Adding a method is adding a
tableau here (and a solver object in :mod:`hugsim.solvers`).
"""

import numpy as np

from .records import Tableau

# Dormand-Prince 5(4) (Dormand and Prince 1980) with the error weights E = b - b* and the
# dense-output matrix P of its continuous extension (Shampine 1986), as exact fractions;
# equal, entry by entry, to the arrays of scipy.integrate.RK45 (tested), so that the two
# paths take the same steps.
DORMAND_PRINCE_54 = Tableau(
    a=np.array([
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
    ]),
    b=np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]),
    c=np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0]),
    e=np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40]),
    p=np.array([
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
         87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
         701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]),
    error_order=4,
)

# The classical fourth-order Runge-Kutta method (Kutta 1901), fixed step. Its dense output
# is the cubic Hermite interpolant of (y, f) at the step ends, y_old + h (f x
# + (3 s - 2 f - f_new) x^2 + (f + f_new - 2 s) x^3) with the mean slope s = sum b_i k_i,
# written as the linear combination of the stages and k_4 = f_new that ``p`` holds.
_RK4_B = np.array([1 / 6, 1 / 3, 1 / 3, 1 / 6])
_FIRST, _LAST = np.eye(5)[0], np.eye(5)[4]
_B_EXT = np.append(_RK4_B, 0.0)
RK4 = Tableau(
    a=np.array([[0.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0]]),
    b=_RK4_B,
    c=np.array([0.0, 0.5, 0.5, 1.0]),
    e=np.zeros(5),
    p=np.column_stack([_FIRST, 3 * _B_EXT - 2 * _FIRST - _LAST, _FIRST + _LAST - 2 * _B_EXT,
                       np.zeros(5)]),
    error_order=0,
)
