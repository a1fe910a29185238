"""An abstract policy in the paper's notation, one ``π_ab(σ, α) = p`` per line.

The paper writes the stochastic abstract policy as π_ab(σ, α_k) = P(α_k | σ).
:func:`format_policy` prints a table that way, the most visited σ first (visits come
from the policy's metadata, as :meth:`TwoLevelSarsa.abstract_policy` records them),
each row's behaviors by decreasing probability; lines starting with ``#`` are
comments. :func:`parse_policy_text` reads it back.

>>> from wrra.relational import AbstractPolicy, Atom, Situation
>>> sigma = Situation.parse("holding(X) ∧ clear(Y)")
>>> policy = AbstractPolicy({sigma: {Atom.parse("stack(X, Y)"): 0.75,
...                                  Atom.parse("putDown(X)"): 0.25}})
>>> text = format_policy(policy)
>>> print(text)
# π_ab: 1 abstract situation, most visited first
<BLANKLINE>
# σ1
π_ab(clear(X) ∧ holding(Y), stack(Y, X)) = 0.75
π_ab(clear(X) ∧ holding(Y), putDown(Y)) = 0.25
>>> parse_policy_text(text) == policy
True
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from wrra.errors import PolicyFormatError
from wrra.relational.logic import Atom, Situation
from wrra.relational.policy import AbstractPolicy
from wrra.relational.vocabulary import Vocabulary

__all__ = ["format_policy", "parse_policy_text"]

_LINE = re.compile(
    r"(?:π_ab|pi_ab)\((?P<sigma>.*), (?P<alpha>[A-Za-z_][A-Za-z0-9_]*\([^()]*\))\)"
    r" = (?P<p>\S+)"
)
#: Printed probabilities have this many significant digits; reading renormalizes a
#: row whose sum is this close to 1.
DIGITS = 6
_SUM_TOLERANCE = 1e-4


def _visits(policy: AbstractPolicy) -> Mapping[str, int]:
    found = policy.metadata.get("visits", {})
    if not isinstance(found, Mapping):
        return {}
    return {k: v for k, v in found.items() if isinstance(v, int) and not isinstance(v, bool)}


def format_policy(policy: AbstractPolicy, top: int | None = None) -> str:
    """π_ab in the paper's notation, most visited σ first (then by text).

    Args:
        policy: the policy.
        top: print only the ``top`` most visited abstract situations.
    """
    visits = _visits(policy)
    table = policy.table
    order = sorted(table, key=lambda sigma: (-visits.get(str(sigma), 0), str(sigma)))
    shown = order if top is None else order[:top]
    source = policy.metadata.get("source")
    episodes = policy.metadata.get("episodes")
    about = ", ".join(
        x
        for x in (
            str(source) if source else "",
            f"{episodes} episodes" if isinstance(episodes, int) else "",
            f"showing {len(shown)}" if len(shown) < len(order) else "",
        )
        if x
    )
    plural = "" if len(order) == 1 else "s"
    lines = [
        f"# π_ab: {len(order)} abstract situation{plural}, most visited first"
        + (f" ({about})" if about else "")
    ]
    for i, sigma in enumerate(shown, 1):
        count = visits.get(str(sigma))
        lines += ["", f"# σ{i}" + (f", visited {count} times" if count is not None else "")]
        row = sorted(table[sigma].items(), key=lambda kv: (-kv[1], str(kv[0])))
        lines += [f"π_ab({sigma}, {alpha}) = {p:.{DIGITS}g}" for alpha, p in row]
    return "\n".join(lines)


def parse_policy_text(
    text: str, vocabulary: Vocabulary | None = None, where: str = "<text>"
) -> AbstractPolicy:
    """Read what :func:`format_policy` prints (comments and blank lines skipped).

    Raises:
        PolicyFormatError: a line that is not ``π_ab(σ, α) = p``, an atom that does
            not parse, a row whose probabilities do not sum to 1, or any fault
            :meth:`AbstractPolicy.load` refuses; the message names the line.
    """
    rows: dict[str, dict[str, float]] = {}
    for number, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        m = _LINE.fullmatch(line)
        if m is None:
            raise PolicyFormatError(f"{where}: line {number}: expected 'π_ab(σ, α) = p'")
        try:
            sigma = Situation.parse(m["sigma"])
            alpha = Atom.parse(m["alpha"])
            p = float(m["p"])
        except ValueError as exc:
            raise PolicyFormatError(f"{where}: line {number}: {str(exc).splitlines()[0]}") from None
        row = rows.setdefault(str(sigma), {})
        if str(alpha) in row:
            raise PolicyFormatError(f"{where}: line {number}: {alpha} given twice for {sigma}")
        row[str(alpha)] = p
    if not rows:
        raise PolicyFormatError(f"{where}: no π_ab line")
    table: dict[Situation, dict[Atom, float]] = {}
    for key, row in rows.items():
        total = sum(row.values())
        if abs(total - 1.0) > _SUM_TOLERANCE:
            raise PolicyFormatError(f"{where}: {key}: probabilities sum to {total!r}, not 1")
        table[Situation.parse(key)] = {Atom.parse(a): p / total for a, p in row.items()}
    try:
        return AbstractPolicy(table, vocabulary=vocabulary)
    except ValueError as exc:
        raise PolicyFormatError(f"{where}: {exc}") from None
