"""Motion command variance (MCV), eqs. 1–8 and Algorithm 1 of the paper (pure numpy).

For a window of ``n`` consecutive command samples starting at sample ``i`` (eqs. 1–2:
``O(t_i) = [o(t_i), o(t_i + k), ..., o(t_i + (n-1) k)]^T``, k the sampling period) the
window covariance is eq. 3/4, ``Sigma_jl = E[(O_j - mu_j)(O_l - mu_l)]`` with
``mu_j = (1/n) sum o_j``, i.e. the *population* (1/n) covariance of the n samples. Its
diagonal is ``Sigma_d`` (eq. 5) and the MCV is ``M(t_i) = w^T Sigma_d w = sum_j w_j^2
Sigma_jj`` (eqs. 6–7), with positive weights ``w``.

**Attachment (Algorithm 1, step 4).** There are ``N - n + 1`` complete windows; window ``s``
covers samples ``s .. s+n-1`` (the paper's loop bound "1, ..., K - n" with 1-based indices
leaves out the last complete window; we keep it). Step 4 attaches each window's value to the
data points; three readings are implemented (``align``, :data:`ALIGNMENTS`):

- ``"start"``: eq. 2's window ``O(t)`` *starts* at ``t``, so window s's value goes to its
  first sample: ``M[s] = v_s``. The last ``n - 1`` samples start no complete window (NaN).
- ``"center"``: window s's value goes to its middle sample ``s + (n - 1) // 2`` (the lower
  middle for even n). The first ``(n - 1) // 2`` and last ``n - 1 - (n - 1) // 2`` samples
  are the middle of no complete window (NaN).
- ``"cover"``: every sample of the window receives the value; a sample in several windows
  keeps the largest, ``M[i] = max {v_s : s <= i <= s + n - 1}``. Every sample lies in at least
  one window, so there is no NaN.

eq. 8 (:func:`select_distribution`) never selects a NaN sample and ``max M`` ignores them.
``"start"`` takes, for the arrival at a subgoal, states up to one window *before* it (the
approach); ``"center"`` splits the window around the event; ``"cover"`` widens the selection
by ``n - 1`` samples on both sides.

**Cost.** :func:`motion_command_variance`, :func:`window_variances` and
:func:`window_covariances` use running sums (blocked cumulative sums), so their cost is
O(N m) (resp. O(N m^2)) whatever ``n`` is; the MCV needs only m + 1 running sums (the
channels, and the weighted sum of their squares). The cumulative sums restart every
``B = max(n, 128)`` samples, which bounds the partial sums by ``B max|o|`` so that the
rounding does not grow with N, and each channel is first shifted by its first sample, which
removes a constant offset such as a PWM neutral. Variances below the rounding bound
(``8 eps (B/n + 1) max o^2``, i.e. a standard deviation below ~1e-6 of the command scale) are
set to 0, so constant windows give exactly 0 as in the loop. The paper's Algorithm 1 loop is
kept as :func:`mcv_algorithm1`, the slow reference the tests compare to.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import maximum_filter1d

from sc_drake.machine.checks import FRACTION, check, check_count

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

_MIN_BLOCK = 128
#: Window-value attachments of Algorithm 1 step 4 (module docstring).
ALIGNMENTS = ("start", "center", "cover")


def _check_commands(commands: np.ndarray, n: int) -> FloatArray:
    o = np.asarray(commands, dtype=float)
    if o.ndim == 1:
        o = o[:, None]
    if o.ndim != 2 or o.shape[1] == 0:
        raise ValueError(f"commands must have shape (N, m) with m >= 1, got {np.shape(commands)}")
    check_count("window n", n, minimum=2)  # samples; a 1-sample variance is 0
    if o.shape[0] < n:
        raise ValueError(f"commands have {o.shape[0]} samples, fewer than the window n = {n}")
    if not np.all(np.isfinite(o)):
        raise ValueError("commands contain NaN or infinite values")
    return o


def _check_weights(weights: np.ndarray | None, m: int) -> FloatArray:
    if weights is None:
        return np.ones(m)
    w = np.asarray(weights, dtype=float).reshape(-1)
    if w.shape != (m,):
        raise ValueError(f"weights must have {m} entries (one per command channel), got {w.size}")
    if not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ValueError(f"weights must be finite and > 0 (eq. 7: w_i in R+), got {w.tolist()}")
    return w


def _block_layout(num: int, n: int) -> tuple[int, int]:
    """Block length B = max(n, 128) and number of blocks (room for prefix index num)."""
    block = max(n, _MIN_BLOCK)
    return block, num // block + 1


def _blocked_buffer(c: int, num: int, n: int) -> tuple[FloatArray, FloatArray]:
    """Zeroed contiguous buffer (c, nblocks, B) and its data view (c, N)."""
    block, nblocks = _block_layout(num, n)
    buf = np.zeros((c, nblocks, block))
    return buf, buf.reshape(c, nblocks * block)[:, :num]


def _window_sums_blocked(buf: FloatArray, num: int, n: int) -> FloatArray:
    """Sums of every window of n consecutive samples, from a :func:`_blocked_buffer`.

    Args:
        buf: (c, nblocks, B) buffer holding the N samples (flattened order) and zeros after;
            overwritten by the running sums.
        num: number of samples N.
        n: window length, 1 <= n <= N.

    Returns:
        Array (c, N - n + 1): ``out[:, i] = x[:, i:i + n].sum(axis=1)``.

    Blocked running sums: with blocks of ``B = max(n, 128)`` samples, let ``E[k]`` be the
    sum of the samples of k's block before k (exclusive prefix *within the block*) and ``T_b``
    block b's total. A window [i, i + n) lies inside one block, ends exactly at a block's end,
    or crosses one boundary (B >= n), so its sum is ``E[i + n] - E[i] + T_b [i mod B + n >= B]``
    with b = i // B. The in-place cumulative sum of each block gives the inclusive prefix
    ``I``; ``Q[k] = I[k - 1]`` (``Q[0] = 0``) equals ``E[k]`` except at block starts k = bB,
    where it is ``T_{b-1}`` instead of 0, which the two corrections below account for.
    Partial sums stay below ``B max|x|``, so the rounding does not grow with N.
    """
    c, nblocks, block = buf.shape
    np.cumsum(buf, axis=2, out=buf)
    totals = buf[:, :, -1].copy()  # T_b
    inclusive = buf.reshape(c, nblocks * block)
    nw = num - n + 1
    sums = np.empty((c, nw))
    sums[:, 0] = inclusive[:, n - 1]  # Q[n] - Q[0]
    np.subtract(inclusive[:, n : n + nw - 1], inclusive[:, : nw - 1], out=sums[:, 1:])
    full = nw // block
    view = sums[:, : full * block].reshape(c, full, block)
    offset_end = block - n + 1  # windows from this offset on end past their block's end
    # Windows crossing into the next block (i mod B + n > B): + T_b. A window ending exactly
    # at its block's end has Q[i + n] = T_b already (E would be 0, the cross term T_b).
    view[:, :, offset_end:] += totals[:, :full, None]
    if full * block + offset_end < nw:
        sums[:, full * block + offset_end :] += totals[:, full, None]
    # Windows starting a block b >= 1: Q[i] = T_{b-1} where E[i] = 0.
    sums[:, block::block] += totals[:, : (nw - 1) // block]
    return sums


def window_sums(x: FloatArray, n: int) -> FloatArray:
    """Sums of every window of n consecutive samples, by blocked running sums.

    Args:
        x: channel-major samples, shape (c, N), any units.
        n: window length in samples, 1 <= n <= N.

    Returns:
        Array (c, N - n + 1): ``out[:, i] = x[:, i:i + n].sum(axis=1)``, units of x. The
        cumulative sums restart every ``max(n, 128)`` samples, so the rounding does not grow
        with N.
    """
    c, num = x.shape
    buf, data = _blocked_buffer(c, num, n)
    data[...] = x
    return _window_sums_blocked(buf, num, n)


def _centred_channels(o: FloatArray) -> FloatArray:
    """Channel-major (m, N) copy of o (N, m) shifted by its first sample (see _fill_shifted)."""
    return o.T - o[0][:, None]


def _fill_shifted(out: FloatArray, o: FloatArray) -> None:
    """Write o (N, m) channel-major into out (m, N), minus the first sample of each channel.

    The shift leaves every window's covariance unchanged and removes a constant offset (such as
    a PWM neutral) from the running sums: shifted values are bounded by the channel's range.
    """
    np.subtract(o.T, o[0][:, None], out=out)


def _rounding_floor(block: int, n: int, scale: float | np.ndarray) -> float | np.ndarray:
    """Rounding bound of a variance from running sums of values up to ``scale`` (squared)."""
    return 8.0 * np.finfo(float).eps * (block / n + 1.0) * scale


def _variances_cm(o: FloatArray, n: int) -> FloatArray:
    """Window variances, channel-major (m, N - n + 1), for validated o (N, m)."""
    num, m = o.shape
    block, _ = _block_layout(num, n)
    buf, data = _blocked_buffer(2 * m, num, n)
    x, x2 = data[:m], data[m:]
    _fill_shifted(x, o)
    np.square(x, out=x2)
    # Variances below the rounding bound are zeroed, so that a window of constant commands
    # gets exactly 0 (as in Algorithm 1) rather than +-1e-17.
    floor = _rounding_floor(block, n, np.max(x2, axis=1))
    sums = _window_sums_blocked(buf, num, n)
    mean_sq, var = sums[:m], sums[m:]
    mean_sq /= n
    np.square(mean_sq, out=mean_sq)
    var /= n
    var -= mean_sq
    var[var < floor[:, None]] = 0.0
    return var


def _mcv_values(o: FloatArray, n: int, w: FloatArray) -> FloatArray:
    """``sum_j w_j^2 Sigma_jj`` for every complete window, shape (N - n + 1,).

    Uses m + 1 running sums instead of 2 m: the window sums of the m channels (for the means)
    and one window sum of ``sum_j w_j^2 o_j^2``, since
    ``M = (1/n) S[sum_j w_j^2 o_j^2] - sum_j w_j^2 (S[o_j] / n)^2``.
    """
    num, m = o.shape
    block, _ = _block_layout(num, n)
    w2 = w * w
    buf, data = _blocked_buffer(m + 1, num, n)
    x = data[:m]
    _fill_shifted(x, o)
    np.dot(w2, x * x, out=data[m])
    floor = _rounding_floor(block, n, float(np.max(data[m])))
    sums = _window_sums_blocked(buf, num, n)
    means = sums[:m]
    means /= n
    np.square(means, out=means)
    values = sums[m]
    values /= n
    values -= w2 @ means
    values[values < floor] = 0.0
    return values


def window_variances(commands: np.ndarray, n: int) -> FloatArray:
    """Diagonal of eq. 3's covariance (eq. 5) for every complete window of n samples.

    Args:
        commands: motion commands o(t) (eq. 1), shape (N, m), any units (normalize with eq. 9
            first so that channels are comparable).
        n: window length in samples, 2 <= n <= N.

    Returns:
        Array (N - n + 1, m): row i holds ``Sigma_jj`` (1/n population variance, eq. 4) of the
        window of samples i .. i+n-1, units of commands squared.
    """
    o = _check_commands(commands, n)
    return _variances_cm(o, n).T


def window_covariances(commands: np.ndarray, n: int) -> FloatArray:
    """Full covariance of eqs. 3–4 for every complete window of n samples.

    Args:
        commands: shape (N, m).
        n: window length in samples, 2 <= n <= N.

    Returns:
        Array (N - n + 1, m, m) of symmetric window covariances (1/n normalization),
        ``out[i]`` for samples i .. i+n-1. Memory is (N - n + 1) m^2 floats.
    """
    o = _check_commands(commands, n)
    x = _centred_channels(o)
    m, num = x.shape
    iu, ju = np.triu_indices(m)
    s1 = window_sums(x, n) / n
    s2 = window_sums(x[iu] * x[ju], n) / n
    upper = (s2 - s1[iu] * s1[ju]).T
    cov = np.empty((num - n + 1, m, m))
    cov[:, iu, ju] = upper
    cov[:, ju, iu] = upper
    diag = np.arange(m)
    cov[:, diag, diag] = np.maximum(cov[:, diag, diag], 0.0)
    return cov


def _check_align(align: str) -> str:
    if align not in ALIGNMENTS:
        raise ValueError(f"align (window alignment) must be one of {ALIGNMENTS}, got {align!r}")
    return align


def attach_window_values(values: np.ndarray, n: int, align: str = "start") -> FloatArray:
    """Attach the values of the N - n + 1 complete windows to the N samples (Algorithm 1,
    step 4; module docstring).

    Args:
        values: per-window values, shape (N - n + 1,), ``values[s]`` for samples s .. s+n-1.
        n: window length in samples (>= 2).
        align: ``"start"``, ``"center"`` or ``"cover"``.

    Returns:
        Array (N,), NaN where no window's value is attached. ``"cover"`` costs O(N) whatever n
        is (a running maximum, :func:`scipy.ndimage.maximum_filter1d`).
    """
    v = np.asarray(values, dtype=float)
    if v.ndim != 1 or v.size == 0:
        raise ValueError(f"values must be 1-D (N - n + 1,) and non-empty, got shape {v.shape}")
    check_count("window n", n, minimum=2)
    align = _check_align(align)
    num = v.size + n - 1
    out = np.full(num, np.nan)
    if align == "start":
        out[: v.size] = v
    elif align == "center":
        half = (n - 1) // 2
        out[half : half + v.size] = v
    else:
        # M[i] = max v[max(0, i-n+1) .. min(i, N-n)]: pad with -inf so that every sample sees
        # exactly the windows that contain it, then a running maximum over n entries ending
        # at i (origin (n - 1) // 2 shifts scipy's centred filter to a trailing one).
        padded = np.concatenate([v, np.full(n - 1, -np.inf)])
        trailing = maximum_filter1d(
            padded, size=n, mode="constant", cval=-np.inf, origin=(n - 1) // 2
        )
        out[:] = trailing
    return out


def motion_command_variance(
    commands: np.ndarray, n: int, weights: np.ndarray | None = None, align: str = "start"
) -> FloatArray:
    """MCV ``M(t) = w^T Sigma_d(t) w`` (eqs. 5–7) attached to every sample (Algorithm 1).

    Args:
        commands: motion commands o(t), shape (N, m) (eq. 1); normalized by eq. 9 in the
            identification pipeline.
        n: window length in samples (2 <= n <= N).
        weights: w (eq. 7), shape (m,), all > 0; default ones.
        align: how window values are attached to samples (module docstring): ``"start"``
            (eq. 2, window starting at the sample), ``"center"`` (window centred on it) or
            ``"cover"`` (largest value over the windows containing it).

    Returns:
        Array (N,): with ``"start"``, ``M[i]`` is the MCV of the window *starting* at sample i
        (samples i .. i+n-1) and the last n - 1 entries are NaN (no complete window); see
        :func:`attach_window_values` for the others. Units: commands squared. Cost O(N m),
        independent of n.
    """
    o = _check_commands(commands, n)
    w = _check_weights(weights, o.shape[1])
    _check_align(align)
    return attach_window_values(_mcv_values(o, n, w), n, align)


def mcv_algorithm1(commands: np.ndarray, n: int, weights: np.ndarray | None = None) -> FloatArray:
    """Slow reference: the paper's Algorithm 1 loop as written (eqs. 2–6, one window at a time).

    For each start index i: collect the n samples i .. i+n-1 (step 2), stack them into the
    n x m matrix O (eq. 2, step 3), compute the covariance Sigma with the window mean
    (eqs. 3–4), its diagonal Sigma_d (eq. 5) and ``M = w^T Sigma_d w`` (eq. 6), and attach M to
    sample i (step 4). Same output convention as :func:`motion_command_variance` (NaN tail).
    Cost O(N n m^2); use only for tests and benchmarks.
    """
    o = _check_commands(commands, n)
    w = _check_weights(weights, o.shape[1])
    num = o.shape[0]
    out = np.full(num, np.nan)
    for i in range(num - n + 1):
        window = o[i : i + n]  # eq. 2: O(t_i), n x m
        mu = window.sum(axis=0) / n  # mu_j = (1/n) sum_t o_jt
        dev = window - mu
        sigma = dev.T @ dev / n  # eqs. 3–4
        sigma_d = np.diag(np.diag(sigma))  # eq. 5
        out[i] = w @ sigma_d @ w  # eq. 6
    return out


def select_distribution(mcv: np.ndarray, gamma: float) -> BoolArray:
    """eq. 8: mask of the samples whose MCV exceeds ``gamma * max_tau M(tau)``.

    Args:
        mcv: M(t), shape (N,), NaN where no complete window starts (never selected).
        gamma: MCV ratio in [0, 1].

    Returns:
        Boolean mask (N,); ``states[mask]`` is the subgoal distribution of eq. 8. The
        inequality is strict, as in the paper.

    Raises:
        ValueError: if gamma is outside [0, 1], or no finite M is positive (constant commands:
            nothing to select).
    """
    m_arr = np.asarray(mcv, dtype=float)
    if m_arr.ndim != 1:
        raise ValueError(f"mcv must be 1-D (N,), got shape {m_arr.shape}")
    check("gamma (MCV ratio)", gamma, FRACTION)
    finite = np.isfinite(m_arr)
    if not np.any(finite) or not np.nanmax(m_arr) > 0.0:
        raise ValueError("MCV is zero everywhere: the commands never change, nothing to select")
    top = float(np.nanmax(m_arr))
    with np.errstate(invalid="ignore"):
        return finite & (m_arr > gamma * top)
