"""Range readings in metres (REP 117) to the fuzzy model's centimetres."""

import numpy as np


def to_centimetres(range_m, min_range_m, max_range_m):
    """Centimetres for the fuzzy model, elementwise.

    +inf or above max_range -> +inf (nothing in range, so far); -inf or below
    min_range -> 0 (too close, so near); NaN -> NaN (invalid: the caller must
    drop the scan). Raises ValueError for limits that are not 0 <= min < max.
    """
    lo, hi = float(min_range_m), float(max_range_m)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 <= lo < hi):
        raise ValueError(f'range limits must satisfy 0 <= min < max, got min={lo} max={hi}')
    r = np.asarray(range_m, dtype=float)
    cm = np.where(r > hi, np.inf, np.where(r < lo, 0.0, r * 100.0))
    return cm if cm.ndim else float(cm)
