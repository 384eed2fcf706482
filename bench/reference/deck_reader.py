"""A small, independent reader of the 1973 LEANS III card decks (thesis section III).

It knows only the card format: the system-type card, the energy sections closed by their END
cards, the force, constant, initial-condition and print sections, and the nine run cards
(title, T0, T1, DT, NMAX, algorithm, error print-out, REL/ABS, EMAX). Cards of one section are
joined, blanks are removed and letters upper-cased. The Fortran expressions are translated
into SymPy by a tokenizer and a recursive-descent parser written here (nothing is evaluated
with Python's eval), so this file shares no code or rules with the Rust deck reader.

Discontinuous Fortran functions are not turned into SymPy's Abs/sign/floor: each occurrence
becomes a *switching term* whose value is frozen behind a mode symbol during an integration
segment (see `Switch`), with the expressions that decide the mode kept as guards. Smooth
functions map to SymPy's own.
"""

import math
import re
from dataclasses import dataclass, field

import sympy as sp

t = sp.Symbol("t", real=True)

# Section END cards, after blanks are removed and letters upper-cased.
DISSIPATIVE_SECTIONS = [
    ("T", "ENDOFKINETICENERGY"),
    ("V", "ENDOFPOTENTIALENERGY"),
    ("D", "ENDOFDISSIPATIONFUNCTION"),
    ("FORCES", "ENDOFFORCES"),
]
CONSERVATIVE_SECTIONS = [("L", "ENDOFLAGRANGIAN")]
TAIL_SECTIONS = [
    ("CONSTANTS", "ENDOFCONSTANTS"),
    ("INITIAL", "ENDOFINITIALCONDITIONS"),
    ("PRINT", "ENDOFPRINT"),
]
RUN_CARDS = ["T0", "T1", "DT", "NMAX", "ALGORITHM", "ERRPRINT", "ERRTYPE", "EMAX"]

COORD = re.compile(r"^Q(\d?)$")
VELOCITY = re.compile(r"^DQ(\d?)DT$")
NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([ED][+-]?\d+)?$")


class DeckError(Exception):
    """A deck this reader cannot take, with the card number (1-based line) it concerns."""

    def __init__(self, line, message):
        super().__init__(f"card {line}: {message}")
        self.line = line


@dataclass
class Card:
    line: int  # 1-based line number in the file
    raw: str  # the card as punched (for the title)
    text: str  # blanks removed, upper case


@dataclass
class Switch:
    """One discontinuous function occurrence, frozen within a segment.

    kind "sign": value +1/-1 held in symbols[0], guard [b]; SIGN(a, b), and ABS(x) as
      x*SIGN(1, x).
    kind "aint": an integer held in symbols[0], guard [x]; AINT(x), and MOD(a, b) as
      a - b*AINT(a/b).
    kind "max"/"min": the value is sum(w_i * guards[i]) with one-hot weights symbols[i];
      the mode is the index of the selected argument of AMAX1/AMIN1.
    """

    kind: str
    symbols: list  # SymPy symbols that carry the frozen mode into the equations
    guards: list  # SymPy expressions in t, coordinates, velocities and earlier modes
    text: str  # what the deck wrote, for the report

    def values(self, mode):
        """The numbers the mode symbols take for `mode`."""
        if self.kind in ("max", "min"):
            return [1.0 if i == mode else 0.0 for i in range(len(self.symbols))]
        return [float(mode)]


@dataclass
class Deck:
    name: str
    system: str  # "DISSIPATIVE" or "CONSERVATIVE"
    coords: list  # coordinate names as on the cards ("Q1", "Q" ...), sorted
    q: list  # SymPy functions q_i(t)
    T: sp.Expr = sp.Integer(0)
    V: sp.Expr = sp.Integer(0)
    D: sp.Expr = sp.Integer(0)
    forces: list = field(default_factory=list)  # one per coordinate
    q0: list = field(default_factory=list)
    v0: list = field(default_factory=list)
    print_list: list = field(default_factory=list)  # "T", "Q1", "DQ1DT" ...
    title: str = ""
    run: dict = field(default_factory=dict)  # T0, T1, DT, NMAX, ... as read
    switches: list = field(default_factory=list)


def read_cards(path):
    with open(path, "rb") as fh:
        data = fh.read()
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError as e:
        raise DeckError(data[: e.start].count(b"\n") + 1, "not ASCII text") from None
    cards = []
    for i, raw in enumerate(text.splitlines(), start=1):
        squeezed = "".join(raw.split()).upper()
        if squeezed:
            cards.append(Card(i, raw.strip(), squeezed))
    return cards


def _take_section(cards, pos, end):
    body = []
    while pos < len(cards):
        if cards[pos].text == end:
            return body, pos + 1
        body.append(cards[pos])
        pos += 1
    last = cards[-1].line if cards else 0
    raise DeckError(last, f"no {end} card")


def parse_number(card, text):
    if not NUMBER.match(text):
        raise DeckError(card.line, f"not a number: {text}")
    return float(text.replace("D", "E"))


# --- expressions -------------------------------------------------------------------------

TOKEN = re.compile(
    r"(?P<num>(\d+\.?\d*|\.\d+)([ED][+-]?\d+)?)|(?P<name>[A-Z][A-Z0-9]*)|(?P<op>\*\*|[-+*/(),])"
)


def tokenize(card_line, text):
    pos, out = 0, []
    while pos < len(text):
        m = TOKEN.match(text, pos)
        if not m:
            raise DeckError(card_line, f"unexpected character {text[pos]!r}")
        out.append((m.lastgroup, m.group(0)))
        pos = m.end()
    out.append(("end", ""))
    return out


def _sign_of(x):
    """Fortran SIGN(1, x) for a number: +1 when x >= 0."""
    return sp.Integer(1) if x >= 0 else sp.Integer(-1)


class ExprParser:
    """Fortran arithmetic: + - (lowest), * /, unary sign, ** (right-assoc.), calls, atoms."""

    def __init__(self, deck, constants, line, text):
        self.deck = deck
        self.constants = constants
        self.line = line
        self.toks = tokenize(line, text)
        self.i = 0

    def peek(self):
        return self.toks[self.i]

    def next(self):
        tok = self.toks[self.i]
        self.i += 1
        return tok

    def expect(self, value):
        kind, got = self.next()
        if got != value:
            raise DeckError(self.line, f"expected {value!r}, found {got or 'end of card'!r}")

    def parse(self):
        e = self.sum()
        if self.peek()[0] != "end":
            raise DeckError(self.line, f"unexpected {self.peek()[1]!r}")
        return e

    def sum(self):
        if self.peek()[0] == "op" and self.peek()[1] in ("+", "-"):
            neg = self.next()[1] == "-"
            e = self.product()
            e = -e if neg else e
        else:
            e = self.product()
        while self.peek()[0] == "op" and self.peek()[1] in ("+", "-"):
            op = self.next()[1]
            r = self.product()
            e = e + r if op == "+" else e - r
        return e

    def product(self):
        e = self.power()
        while self.peek()[0] == "op" and self.peek()[1] in ("*", "/"):
            op = self.next()[1]
            r = self.power()
            if op == "/" and isinstance(e, sp.Integer) and isinstance(r, sp.Integer):
                raise DeckError(self.line, "integer division of two integer literals")
            e = e * r if op == "*" else e / r
        return e

    def power(self):
        base = self.atom()
        if self.peek() == ("op", "**"):
            self.next()
            # Fortran allows a signed exponent only in parentheses; accept a sign anyway.
            if self.peek()[0] == "op" and self.peek()[1] in ("+", "-"):
                neg = self.next()[1] == "-"
                ex = self.power()
                ex = -ex if neg else ex
            else:
                ex = self.power()
            return base**ex
        return base

    def args(self):
        self.expect("(")
        out = [self.sum()]
        while self.peek() == ("op", ","):
            self.next()
            out.append(self.sum())
        self.expect(")")
        return out

    def atom(self):
        kind, text = self.next()
        if kind == "num":
            if re.fullmatch(r"\d+", text):
                return sp.Integer(int(text))
            return sp.Float(float(text.replace("D", "E")), precision=53)
        if kind == "op" and text == "(":
            e = self.sum()
            self.expect(")")
            return e
        if kind == "name":
            if self.peek() == ("op", "("):
                return self.call(text, self.args())
            return self.name(text)
        raise DeckError(self.line, f"unexpected {text or 'end of card'!r}")

    def name(self, text):
        if text == "T":
            return t
        m = COORD.match(text)
        if m:
            return self.deck.q[self.deck.coords.index(text)]
        m = VELOCITY.match(text)
        if m:
            return self.deck.q[self.deck.coords.index("Q" + m.group(1))].diff(t)
        if text in self.constants:
            return sp.Float(self.constants[text], precision=53)
        raise DeckError(self.line, f"undefined constant {text}")

    def call(self, fn, a):
        smooth = {
            "SIN": sp.sin, "COS": sp.cos, "TAN": sp.tan, "SQRT": sp.sqrt, "EXP": sp.exp,
            "ALOG": sp.log, "ATAN": sp.atan, "TANH": sp.tanh,
        }
        arity = {"ATAN2": 2, "SIGN": 2, "MOD": 2, "ALOG10": 1, "AINT": 1, "ABS": 1}
        if fn in smooth:
            arity[fn] = 1
        if fn in ("AMAX1", "AMIN1"):
            if len(a) < 2:
                raise DeckError(self.line, f"{fn} needs at least two arguments")
        elif fn not in arity:
            raise DeckError(self.line, f"unknown function {fn}")
        elif len(a) != arity[fn]:
            raise DeckError(self.line, f"{fn} takes {arity[fn]} argument(s), got {len(a)}")
        if fn in smooth:
            return smooth[fn](a[0])
        if fn == "ALOG10":
            return sp.log(a[0]) / sp.log(10)
        if fn == "ATAN2":
            return sp.atan2(a[0], a[1])
        if fn == "ABS":
            return a[0] * self.switch("sign", [a[0]], fn)
        if fn == "SIGN":
            magnitude = a[0] * self.switch("sign", [a[0]], "ABS")
            return magnitude * self.switch("sign", [a[1]], fn)
        if fn == "AINT":
            return self.switch("aint", [a[0]], fn)
        if fn == "MOD":
            return a[0] - a[1] * self.switch("aint", [a[0] / a[1]], fn)
        return self.select("max" if fn == "AMAX1" else "min", a, fn)

    def switch(self, kind, guards, fn):
        g = guards[0]
        if g.is_number:
            # A constant argument switches nowhere: evaluate it now.
            x = float(g)
            return _sign_of(x) if kind == "sign" else sp.Integer(math.trunc(x))
        mode = sp.Symbol(f"m{len(self.deck.switches)}", real=True)
        self.deck.switches.append(Switch(kind, [mode], [g], f"{fn} on card {self.line}"))
        return mode

    def select(self, kind, args, fn):
        pick = max if kind == "max" else min
        numbers = [float(x) for x in args if x.is_number]
        rest = [x for x in args if not x.is_number]
        if numbers:
            rest.append(sp.Float(pick(numbers), precision=53))
        if len(rest) == 1:
            return rest[0]
        k = len(self.deck.switches)
        weights = [sp.Symbol(f"w{k}_{i}", real=True) for i in range(len(rest))]
        self.deck.switches.append(Switch(kind, weights, rest, f"{fn} on card {self.line}"))
        return sp.Add(*[w * x for w, x in zip(weights, rest)])


def _joined(cards):
    return "".join(c.text for c in cards), (cards[0].line if cards else 0)


def _names_in(text, line):
    return {tok for kind, tok in tokenize(line, text) if kind == "name"}


def read_deck(path, name):
    cards = read_cards(path)
    if not cards:
        raise DeckError(1, "empty deck")
    system_card = cards[0]
    if system_card.text == "DISSIPATIVESYSTEM":
        system, sections = "DISSIPATIVE", DISSIPATIVE_SECTIONS
    elif system_card.text == "CONSERVATIVESYSTEM":
        system, sections = "CONSERVATIVE", CONSERVATIVE_SECTIONS
    else:
        raise DeckError(system_card.line, "first card is not DISSIPATIVE/CONSERVATIVE SYSTEM")
    pos = 1
    body = {}
    for key, end in sections + TAIL_SECTIONS:
        body[key], pos = _take_section(cards, pos, end)
    run_cards = cards[pos:]
    if len(run_cards) != 1 + len(RUN_CARDS):
        raise DeckError(run_cards[-1].line if run_cards else cards[-1].line,
                        f"expected {1 + len(RUN_CARDS)} run cards after END OF PRINT, "
                        f"found {len(run_cards)}")

    constants = {}
    for c in body["CONSTANTS"]:
        lhs, eq, rhs = c.text.partition("=")
        if not eq or not re.fullmatch(r"[A-Z][A-Z0-9]*", lhs):
            raise DeckError(c.line, "a constant card is NAME=VALUE")
        if lhs == "T" or COORD.match(lhs) or VELOCITY.match(lhs) or lhs in constants:
            raise DeckError(c.line, f"{lhs} cannot be (re)defined as a constant")
        constants[lhs] = parse_number(c, rhs)

    # The coordinates are the Q names the energies use (a velocity DQiDT implies Qi).
    energy_keys = [k for k, _ in sections if k != "FORCES"]
    names = set()
    for k in energy_keys:
        names |= _names_in(*_joined(body[k]))
    coords = set()
    for n in names:
        m = COORD.match(n) or VELOCITY.match(n)
        if m:
            coords.add("Q" + m.group(1))
    coords = sorted(coords, key=lambda s: (len(s), s))
    deck = Deck(name, system, coords, [sp.Function(c, real=True)(t) for c in coords])

    def expr(cards_, text=None, line=None):
        if text is None:
            text, line = _joined(cards_)
        if not text:
            return sp.Integer(0)
        return ExprParser(deck, constants, line, text).parse()

    if system == "DISSIPATIVE":
        deck.T, deck.V, deck.D = (expr(body[k]) for k in ("T", "V", "D"))
        forces = {}
        for c in body["FORCES"]:
            m = re.match(r"^F\((Q\d?)\)=(.*)$", c.text)
            if not m:
                raise DeckError(c.line, "a force card is F(QI)=expression")
            if m.group(1) not in coords:
                raise DeckError(c.line, f"{m.group(1)} is not a coordinate")
            forces[m.group(1)] = expr(None, m.group(2), c.line)
        deck.forces = [forces.get(c, sp.Integer(0)) for c in coords]
    else:
        deck.T = expr(body["L"])  # derive() forms L = T - V; V = D = 0
        deck.forces = [sp.Integer(0) for _ in coords]

    initial = {}
    for c in body["INITIAL"]:
        lhs, eq, rhs = c.text.partition("=")
        if not eq or not (COORD.match(lhs) or VELOCITY.match(lhs)):
            raise DeckError(c.line, "an initial condition is QI=VALUE or DQIDT=VALUE")
        initial[lhs] = parse_number(c, rhs)
    deck.q0 = [initial.get(c, 0.0) for c in coords]
    deck.v0 = [initial.get("D" + c + "DT", 0.0) for c in coords]

    for c in body["PRINT"]:
        m = COORD.match(c.text) or VELOCITY.match(c.text)
        if c.text != "T" and not (m and "Q" + m.group(1) in coords):
            raise DeckError(c.line, f"print item {c.text} is not T, a coordinate or a velocity")
        deck.print_list.append(c.text)

    _prune_switches(deck)
    deck.title = run_cards[0].raw
    for key, c in zip(RUN_CARDS, run_cards[1:]):
        deck.run[key] = c.text if key == "ERRTYPE" else parse_number(c, c.text)
    return deck


def _prune_switches(deck):
    """Drop switching terms the equations no longer contain (e.g. ABS(X)*0.0 folded to 0).

    A term is kept if its symbols occur in an energy or force, or in the guard of a kept term;
    keeping a dead one would only add restarts that change nothing.
    """
    live = set()
    for e in [deck.T, deck.V, deck.D, *deck.forces]:
        live |= sp.sympify(e).free_symbols
    changed = True
    while changed:
        changed = False
        for s in deck.switches:
            if live.isdisjoint(s.symbols):
                continue
            for g in s.guards:
                new = g.free_symbols - live
                if new:
                    live |= new
                    changed = True
    deck.switches = [s for s in deck.switches if not live.isdisjoint(s.symbols)]
