# ---- The tape's scalar semantics (ergon-tape/src/semantics.rs) --------------------------
# Python's math module raises where IEEE arithmetic gives NaN or an infinity; these helpers
# give the IEEE results instead.

def e_div(a, b):
    if b == 0.0:
        if a == 0.0 or a != a:
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)
    return a / b


def e_powi(x, n):
    """x^n by binary exponentiation over the bits of |n|, low bit first, in the tape's order."""
    e = abs(n)
    square, product = x, None
    while e != 0:
        if e & 1:
            product = square if product is None else product * square
        e >>= 1
        if e != 0:
            square = square * square
    magnitude = 1.0 if product is None else product
    return e_div(1.0, magnitude) if n < 0 else magnitude


def e_pow(a, b):
    try:
        return math.pow(a, b)
    except OverflowError:
        return math.inf
    except ValueError:
        return math.inf if a == 0.0 and b < 0.0 else math.nan


def e_sqrt(x):
    return math.nan if x < 0.0 else math.sqrt(x)


def e_log(x):
    if x < 0.0:
        return math.nan
    return -math.inf if x == 0.0 else math.log(x)


def e_exp(x):
    try:
        return math.exp(x)
    except OverflowError:
        return math.inf


def e_sin(x):
    return math.nan if math.isinf(x) else math.sin(x)


def e_cos(x):
    return math.nan if math.isinf(x) else math.cos(x)


def e_tan(x):
    return math.nan if math.isinf(x) else math.tan(x)


def e_trunc(x):
    if not math.isfinite(x):
        return x
    return math.copysign(float(math.trunc(x)), x)


def e_sign(a, b):
    """Fortran SIGN(a, b): |a| when b >= 0 (also b = -0), else -|a| (so -|a| for NaN)."""
    return abs(a) if b >= 0.0 else -abs(a)


def e_min(a, b):
    """IEEE 754-2019 minimum: NaN if either is NaN; -0 < +0."""
    if a != a or b != b:
        return math.nan
    if a == b:
        return a if math.copysign(1.0, a) < 0.0 else b
    return a if a < b else b


def e_max(a, b):
    """IEEE 754-2019 maximum: NaN if either is NaN; +0 > -0."""
    if a != a or b != b:
        return math.nan
    if a == b:
        return b if math.copysign(1.0, a) < 0.0 else a
    return a if a > b else b
