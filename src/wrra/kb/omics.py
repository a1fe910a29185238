"""The OMICS knowledge base: counts, KnowRob's Lidstone estimates and place inference.

Counts (DESIGN.md section 4): N entries, n(r) entries of room r, n(o, r) of the pair,
V distinct subjects (object classes), λ = 0.5 by default.

* ``probability_given(o, r)`` = P̂(o | r) = (n(o, r) + λ) / (n(r) + λ·V), as in
  KnowRob's ``omics.pl``.
* ``bayes_probability_given(o)``: KnowRob's ``bayes_probability_given/4``. Its
  denominator reuses the *queried* room's prior, so the prior cancels and the result
  is P̂(o | r) / Σ_r' P̂(o | r'). ``prior="empirical"`` gives the proper posterior
  P̂(o | r)·n(r) / Σ_r' P̂(o | r')·n(r').
* ``room_posterior(o1..on)``: the paper's product rule (section 2.1),
  P(r | o1..on) ∝ P(r)·Π_i P̂(o_i | r), with a uniform prior by default. Each entry of
  ``objects`` is one observation, so two chairs multiply P̂(Chair | r) twice (as the
  paper's loop over detected objects does). The pgmpy engine observes each class
  once and refuses repeats.

>>> kb = OmicsKB.from_counts({"Kitchen": {"Oven": 3}, "LivingRoom": {"Sofa": 2}})
>>> kb.probability_given("Oven", "Kitchen")  # (3 + 0.5) / (3 + 0.5 * 2)
0.875
>>> kb.most_likely_room(["Sofa"])
'LivingRoom'
"""

from __future__ import annotations

import difflib
import functools
import math
import numbers
import operator
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from types import MappingProxyType

import numpy as np

from wrra.errors import KnowledgeBaseError, UnknownConceptError
from wrra.kb.hierarchy import ClassHierarchy
from wrra.kb.names import KNOWROB_OLD, constant_name, local_name
from wrra.kb.rdf import read_files
from wrra.kb.results import Resolution, RoomDistribution

__all__ = ["MAX_ENTRIES", "OmicsKB", "shipped_files"]

_POSTERIOR_PRIORS = ("uniform", "empirical")
_BAYES_PRIORS = ("knowrob", "uniform", "empirical")
_ENGINES = ("numpy", "pgmpy")
#: Below this the product of per-object rows is recomputed in log space (underflow).
_TINY = 1e-250
_SHIPPED_SUFFIXES = (".rdf", ".owl", ".ttl")
#: Most entries a knowledge base may hold: counts and totals stay exact in float64 (and
#: in the int64 count table), so no probability is ever computed from a wrapped sum.
MAX_ENTRIES = 2**53


def _check_lam(lam: object) -> float:
    if isinstance(lam, bool) or not isinstance(lam, numbers.Real):
        raise ValueError(f"lam must be a number in (0, 1], got {lam!r}")
    value = float(lam)
    if not (0.0 < value <= 1.0):  # also rejects NaN
        raise ValueError(f"lam must be in (0, 1], got {lam!r}")
    return value


def _bad_choice(value: object, allowed: tuple[str, ...], what: str) -> ValueError:
    return ValueError(f"{what} must be one of {', '.join(map(repr, allowed))}; got {value!r}")


def _check_choice(value: object, allowed: tuple[str, ...], what: str) -> str:
    if value not in allowed:
        raise _bad_choice(value, allowed, what)
    return value  # type: ignore[return-value]


def _close(name: str, candidates: Iterable[str], n: int = 3) -> list[str]:
    pool = sorted(set(candidates))
    same_case = [c for c in pool if c.lower() == name.lower()]
    fuzzy = difflib.get_close_matches(name, pool, n=n, cutoff=0.6)
    lowered = {c.lower(): c for c in pool}
    fuzzy += [lowered[c] for c in difflib.get_close_matches(name.lower(), list(lowered), n=n)]
    out: list[str] = []
    for c in same_case + fuzzy:
        if c not in out:
            out.append(c)
    return out[:n]


class OmicsKB:
    """OMICS object-location facts with KnowRob's probabilities and place inference.

    Build one with :meth:`load` (the shipped home knowledge), :meth:`from_rdf` or
    :meth:`from_counts`. A knowledge base never changes after construction, so one
    instance can be shared (``load()`` returns the same one for the same ``lam``).

    Concepts are named by KnowRob local name (``"Sofa"``) or full IRI under either
    KnowRob namespace. Object classes without facts back off through the class
    hierarchy (:meth:`resolve`).
    """

    def __init__(
        self,
        counts: Mapping[str, Mapping[str, int]],
        *,
        lam: float = 0.5,
        subclass_of: Iterable[tuple[str, str]] = (),
        graph: object | None = None,
        sources: Sequence[str] = (),
    ) -> None:
        """Build from ``{room: {object: count}}``; prefer the ``from_*`` constructors.

        Rooms and objects with no entries are dropped (they are not in the facts).
        The room order of ``counts`` is the listing order (:attr:`room_listing_order`).
        """
        self._lam = _check_lam(lam)
        cleaned: dict[str, dict[str, int]] = {}
        for room, row in counts.items():
            room_name = local_name(room)
            for obj, n in row.items():
                if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 0:
                    raise ValueError(
                        f"count of ({obj}, {room}) must be a non-negative int, got {n!r}"
                    )
                if n:
                    into = cleaned.setdefault(room_name, {})
                    key = local_name(obj)
                    into[key] = into.get(key, 0) + int(n)
        if not cleaned:
            where = ", ".join(sources) or "the counts"
            raise KnowledgeBaseError(f"{where}: no OmicsLocations entries")
        total = sum(n for row in cleaned.values() for n in row.values())  # Python ints
        if total > MAX_ENTRIES:
            biggest = max(cleaned, key=lambda r: sum(cleaned[r].values()))
            raise ValueError(
                f"counts total {total} entries ({biggest}: {sum(cleaned[biggest].values())}), "
                f"more than the {MAX_ENTRIES} (2**53) a knowledge base can hold exactly"
            )
        self._sources = tuple(sources)
        self._listing = tuple(cleaned)
        self._rooms = tuple(sorted(cleaned))
        self._objects = tuple(sorted({o for row in cleaned.values() for o in row}))
        self._room_index = MappingProxyType({r: i for i, r in enumerate(self._rooms)})
        self._object_index = MappingProxyType({o: j for j, o in enumerate(self._objects)})
        table = np.zeros((len(self._rooms), len(self._objects)), dtype=np.int64)
        for room, row in cleaned.items():
            for obj, n in row.items():
                table[self._room_index[room], self._object_index[obj]] = n
        self._hierarchy = ClassHierarchy(subclass_of)
        self._graph = graph
        self._compute(table)
        self._resolved: dict[str, tuple[Resolution, int]] = {}
        self._index_of: dict[str, int] = {}
        self._resolve = self.resolve
        self._answerable: tuple[str, ...] | None = None
        self._networks: dict[str, tuple[object, str]] = {}
        constants: dict[str, list[str]] = {}
        for room in self._rooms:
            constants.setdefault(constant_name(room), []).append(room)
        self._constants = MappingProxyType(constants)

    # Pickling: the shipped KB (in every env) travels as "load it again", others as
    # their state with the read-only mappings turned into dicts.
    _shipped_key: tuple[str | None, float] | None = None

    def __reduce__(self):
        if self._shipped_key is not None:
            return (_load_shipped, self._shipped_key)
        return super().__reduce__()

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        for key, value in state.items():
            if isinstance(value, MappingProxyType):
                state[key] = dict(value)
        state["_resolve"] = None  # a bound method of this object
        return state

    def __setstate__(self, state: dict) -> None:
        for key in ("_room_index", "_object_index", "_constants"):
            state[key] = MappingProxyType(state[key])
        self.__dict__.update(state)
        self._resolve = self.resolve

    def _compute(self, table: np.ndarray) -> None:
        lam = self._lam
        n_rooms, n_objects = table.shape
        self._counts = table
        self._room_totals = table.sum(axis=1)
        self._n = int(table.sum())
        likelihood = (table + lam) / (self._room_totals[:, None] + lam * n_objects)
        self._likelihood = likelihood
        self._log_likelihood = np.log(likelihood)
        # Objects-major copy: a posterior sums rows of this, contiguous in memory.
        self._log_likelihood_t = np.ascontiguousarray(self._log_likelihood.T)
        self._empirical = self._room_totals / self._n
        self._log_prior = {
            "uniform": np.full(n_rooms, -math.log(n_rooms)),
            "empirical": np.log(self._empirical),
        }
        for arr in (
            table,
            self._room_totals,
            likelihood,
            self._log_likelihood,
            self._log_likelihood_t,
            self._empirical,
            *self._log_prior.values(),
        ):
            arr.flags.writeable = False
        # Per-object normalised rows as Python floats: the product rule over a few
        # objects is then a handful of float products (no numpy call overhead).
        uniform = likelihood / likelihood.sum(axis=0, keepdims=True)
        weighted = likelihood * self._empirical[:, None]
        weighted /= weighted.sum(axis=0, keepdims=True)
        self._uniform_rows = [tuple(col) for col in uniform.T.tolist()]
        self._empirical_rows = [tuple(col) for col in weighted.T.tolist()]
        self._empirical_list = self._empirical.tolist()
        self._knowrob_rows = [self._knowrob_bayes(j) for j in range(n_objects)]
        typical: dict[str, list[tuple[float, str]]] = {r: [] for r in self._rooms}
        for j, obj in enumerate(self._objects):
            row = self._uniform_rows[j]
            best = max(range(n_rooms), key=lambda i: (row[i], -i))
            typical[self._rooms[best]].append((-row[best], obj))
        self._typical = {r: tuple(o for _, o in sorted(v)) for r, v in typical.items()}

    def _knowrob_bayes(self, j: int) -> tuple[float, ...]:
        # omics.pl, bayes_probability_given/4, in its own order of operations:
        # P = (P̂(o|r) · P(r)) / Σ_r' (P̂(o|r') · P(r)), the sum over rooms in listing
        # order, where P(r) is the queried room's prior in every term of the sum.
        col = self._likelihood[:, j].tolist()
        prior = self._empirical.tolist()
        order = [self._room_index[r] for r in self._listing]
        out = []
        for i in range(len(self._rooms)):
            total = 0.0
            for k in order:
                total += col[k] * prior[i]
            out.append((col[i] * prior[i]) / total)
        return tuple(out)

    # ------------------------------------------------------------------ constructors

    @classmethod
    def from_rdf(cls, *paths: str | os.PathLike[str], lam: float = 0.5) -> OmicsKB:
        """Load OMICS facts (and any ``rdfs:subClassOf`` pairs) from RDF files.

        Files may be RDF/XML (``.rdf``, ``.owl``, ``.xml``, and any other suffix) or
        Turtle (``.ttl``; also N-Triples ``.nt`` and N3 ``.n3``), under either KnowRob
        IRI; all are merged into one graph. Nothing outside the given files is read:
        JSON-LD (``.jsonld``, ``.json``) is refused, and RDF/XML may declare only small
        internal entities such as KnowRob's namespace shortcuts (limits in
        :mod:`wrra.kb.xmlguard`).

        Raises:
            KnowledgeBaseError: a file is missing, malformed or refused (external or
                oversized entities, JSON-LD), an entry lacks its subject or object, or
                the files hold no entries. The message names the file.
            ValueError: ``lam`` is outside (0, 1], or no path is given.
        """
        lam = _check_lam(lam)
        if not paths:
            raise ValueError("OmicsKB.from_rdf needs at least one file")
        loaded = read_files(paths)
        counts: dict[str, dict[str, int]] = {}
        for fact in loaded.facts:
            row = counts.setdefault(fact.room, {})
            row[fact.subject] = row.get(fact.subject, 0) + 1
        return cls(
            counts,
            lam=lam,
            subclass_of=loaded.subclass_of,
            graph=loaded.graph,
            sources=tuple(str(p) for p in paths),
        )

    @classmethod
    def from_counts(
        cls,
        counts: Mapping[str, Mapping[str, int]],
        *,
        lam: float = 0.5,
        subclass_of: Iterable[tuple[str, str]] = (),
    ) -> OmicsKB:
        """A knowledge base from ``{room: {object: count}}`` (zero counts are no facts).

        ``subclass_of`` holds ``(subclass, superclass)`` pairs for backoff.

        Raises:
            ValueError: a count is not a non-negative int, or the counts total more
                than :data:`MAX_ENTRIES` entries.
            KnowledgeBaseError: every count is zero.
        """
        return cls(counts, lam=lam, subclass_of=subclass_of)

    @classmethod
    def load(cls, lam: float = 0.5) -> OmicsKB:
        """The shipped home knowledge (``data/omics/``), parsed once per ``lam``.

        Repeated calls are cheap: the parsed knowledge base is cached (a failed load
        is not).
        """
        lam = _check_lam(lam)
        return _load_shipped(os.environ.get("WRRA_DATA"), lam)

    # ------------------------------------------------------------------ vocabulary

    @property
    def rooms(self) -> tuple[str, ...]:
        """Room classes with facts, sorted."""
        return self._rooms

    @property
    def objects(self) -> tuple[str, ...]:
        """Object classes with facts (the V distinct subjects), sorted."""
        return self._objects

    @property
    def room_listing_order(self) -> tuple[str, ...]:
        """Rooms in order of first appearance in the facts (how KnowRob lists them)."""
        return self._listing

    @property
    def room_index(self) -> Mapping[str, int]:
        """Room class → row of :attr:`log_probability_matrix` (and posterior vectors)."""
        return self._room_index

    @property
    def object_index(self) -> Mapping[str, int]:
        """Object class → column of :attr:`log_probability_matrix`."""
        return self._object_index

    @property
    def hierarchy(self) -> ClassHierarchy:
        """The class hierarchy used for backoff (may be empty)."""
        return self._hierarchy

    @property
    def lam(self) -> float:
        """The Lidstone parameter λ."""
        return self._lam

    @property
    def entries(self) -> int:
        """N, the number of OMICS entries."""
        return self._n

    @property
    def sources(self) -> tuple[str, ...]:
        """The files the facts came from (empty when built from counts)."""
        return self._sources

    @property
    def count_matrix(self) -> np.ndarray:
        """n(o, r) as a read-only ``(rooms, objects)`` integer array."""
        return self._counts

    @property
    def log_probability_matrix(self) -> np.ndarray:
        """log P̂(o | r) as a read-only ``(rooms, objects)`` array."""
        return self._log_likelihood

    @property
    def graph(self):
        """The loaded facts as an ``rdflib.Graph`` (for your own SPARQL).

        Counts were taken when the knowledge base was built; editing the graph does
        not change them. Built on first use for a knowledge base made from counts.
        """
        if self._graph is None:
            self._graph = _counts_graph(self._listing, self._rooms, self._objects, self._counts)
        return self._graph

    def room_entries(self, room: str) -> int:
        """n(r), the number of entries of ``room``."""
        return int(self._room_totals[self._room(room)])

    def room_from_constant(self, constant: str) -> str:
        """The room class of a relational constant: ``"livingroom"`` → ``"LivingRoom"``."""
        rooms = self._constants.get(constant)
        if rooms is None:
            close = _close(constant, self._constants)
            hint = f"; closest: {', '.join(close)}" if close else ""
            raise UnknownConceptError(
                f"unknown room constant {constant!r}{hint} (known: {', '.join(self._constants)})"
            )
        if len(rooms) > 1:
            raise KnowledgeBaseError(f"room constant {constant!r} is ambiguous: {', '.join(rooms)}")
        return rooms[0]

    # ------------------------------------------------------------------ name resolution

    def _room(self, room: str) -> int:
        name = local_name(room)
        index = self._room_index.get(name)
        if index is None:
            if name in self._object_index:
                raise UnknownConceptError(f"{name!r} is an object class, not a room class")
            close = _close(name, self._rooms)
            hint = f"; closest: {', '.join(close)}" if close else ""
            raise UnknownConceptError(
                f"unknown room class {name!r}{hint} (known rooms: {', '.join(self._rooms)})"
            )
        return index

    def _known_object(self, obj: str) -> int:
        name = local_name(obj)
        index = self._object_index.get(name)
        if index is None:
            raise self._unknown_object(name)
        return index

    def _unknown_object(self, name: str) -> UnknownConceptError:
        if name in self._room_index:
            return UnknownConceptError(f"{name!r} is a room class, not an object class")
        close = [c for c in _close(name, self._answerable_names(), n=4) if c != name][:3]
        hint = f"closest known names: {', '.join(close)}" if close else "no close known names"
        if name in self._hierarchy:
            ancestors = self._hierarchy.ancestors(name)
            which = f"any of its ancestors ({', '.join(ancestors)})" if ancestors else "an ancestor"
            return UnknownConceptError(
                f"object class {name!r} has no facts, nor has {which}; {hint}"
            )
        return UnknownConceptError(f"unknown object class {name!r}; {hint}")

    def _answerable_names(self) -> tuple[str, ...]:
        # Suggestions are names a query would accept: classes with facts and the
        # hierarchy classes that back off to one.
        if self._answerable is None:
            has = self._object_index.__contains__
            backed = [c for c in self._hierarchy.classes if self._hierarchy.nearest(c, has)]
            self._answerable = tuple(sorted({*self._objects, *backed}))
        return self._answerable

    def resolve(self, obj: str) -> Resolution:
        """Which class answers queries about ``obj`` (itself, or its nearest ancestor
        with facts: ``GasStove`` → ``Stove``).

        Raises:
            UnknownConceptError: neither ``obj`` nor any ancestor has facts; the
                message names the class and the closest known names.
        """
        return self._lookup(obj)[0]

    def _lookup(self, obj: str) -> tuple[Resolution, int]:
        if not isinstance(obj, str):
            raise TypeError(f"an object class is named by a string, got {obj!r}")
        hit = self._resolved.get(obj)
        if hit is not None:
            return hit
        name = local_name(obj)
        if name in self._object_index:
            hit = (Resolution(name, name, False), self._object_index[name])
        else:
            used = self._hierarchy.nearest(name, self._object_index.__contains__)
            if used is None:
                raise self._unknown_object(name)
            hit = (Resolution(name, used, True), self._object_index[used])
        self._resolved[obj] = hit
        self._index_of[obj] = hit[1]
        return hit

    # ------------------------------------------------------------------ KnowRob queries

    def count(self, obj: str, room: str) -> int:
        """n(o, r): how many entries say ``obj`` is in ``room`` (no backoff)."""
        return int(self._counts[self._room(room), self._known_object(obj)])

    def probability_given(self, obj: str, room: str) -> float:
        """P̂(o | r) = (n(o, r) + λ) / (n(r) + λ·V), KnowRob's Lidstone estimate."""
        i = self._room(room)
        _, j = self._lookup(obj)
        return float(self._likelihood[i, j])

    def bayes_probability_given(self, obj: str, prior: str = "knowrob") -> RoomDistribution:
        """P(room | obj) for every room.

        Args:
            obj: An object class (backs off through the hierarchy).
            prior: ``"knowrob"`` (default; also ``"uniform"``): KnowRob's result, in
                which the prior cancels, P̂(o | r) / Σ_r' P̂(o | r'). ``"empirical"``:
                the proper posterior with P(r) = n(r) / N.
        """
        _check_choice(prior, _BAYES_PRIORS, "prior")
        j = self._lookup(obj)[1]
        row = self._knowrob_rows[j] if prior != "empirical" else self._empirical_rows[j]
        return RoomDistribution(self._rooms, self._room_index, row, 1.0, (obj,), self._resolve)

    # ------------------------------------------------------------------ place inference

    def room_posterior(
        self, objects: Sequence[str], prior: str = "uniform", engine: str = "numpy"
    ) -> RoomDistribution:
        """P(room | o1..on) by the paper's product rule.

        Args:
            objects: Observed object classes, one entry per observation.
            prior: ``"uniform"`` (the paper's assumption) or ``"empirical"``
                (P(r) = n(r) / N).
            engine: ``"numpy"`` (closed form over precomputed tables, fast) or
                ``"pgmpy"`` (exact inference in :meth:`bayesian_network`; each class
                at most once).

        Raises:
            ValueError: ``objects`` is empty, an option is unknown, or the pgmpy
                engine gets one class twice (after backoff).
            UnknownConceptError: an object class cannot be resolved.
        """
        # Hot path: perception calls this after every behavior.
        if objects.__class__ is not tuple:
            if isinstance(objects, str):
                raise TypeError(
                    f"objects must be a sequence of class names, not the string {objects!r}"
                )
            objects = tuple(objects)
        index_of = self._index_of
        try:
            indices = [index_of[o] for o in objects]
        except (KeyError, TypeError):
            indices = [self._lookup(o)[1] for o in objects]
        if not indices:
            raise ValueError("room_posterior needs at least one observed object")
        if engine == "numpy":
            if prior == "uniform":
                weights = None
            elif prior == "empirical":
                weights = self._empirical_list
            else:
                raise _bad_choice(prior, _POSTERIOR_PRIORS, "prior")
            if len(indices) == 1:
                # Single-object posteriors are precomputed.
                rows = self._uniform_rows if weights is None else self._empirical_rows
                scores, scale = rows[indices[0]], 1.0
            else:
                scores, scale = self._product(indices, weights)
        elif engine == "pgmpy":
            if prior not in _POSTERIOR_PRIORS:
                raise _bad_choice(prior, _POSTERIOR_PRIORS, "prior")
            scores, scale = self._posterior_pgmpy(objects, indices, prior), 1.0
        else:
            raise _bad_choice(engine, _ENGINES, "engine")
        return RoomDistribution(
            self._rooms, self._room_index, scores, scale, objects, self._resolve
        )

    def _product(
        self, indices: list[int], weights: list[float] | None
    ) -> tuple[Sequence[float], float]:
        # Π_i of per-object normalised rows ∝ Π_i P̂(o_i | r); the prior enters once.
        # Plain float products beat numpy's per-call overhead at this size. Returns
        # the scores and their normalising factor.
        rows = self._uniform_rows
        if len(indices) <= 6:
            it = iter(indices)
            scores = rows[next(it)]
            for j in it:
                scores = list(map(operator.mul, scores, rows[j]))
        else:
            scores = list(map(math.prod, zip(*[rows[j] for j in indices], strict=True)))
        if weights is not None:
            scores = list(map(operator.mul, scores, weights))
        total = sum(scores)
        if total < _TINY:  # many objects: the product underflows, use logs instead
            prior = "uniform" if weights is None else "empirical"
            return self.room_posterior_vector(indices, prior).tolist(), 1.0
        return scores, 1.0 / total

    def room_posterior_vector(
        self, object_indices: Sequence[int] | np.ndarray, prior: str = "uniform"
    ) -> np.ndarray:
        """The posterior as an array over :attr:`rooms`, from object column indices.

        The hot path for callers that keep indices (:attr:`object_index`): the
        log-posterior is the log prior plus a sum of rows of the precomputed
        log-probability matrix, then normalised. No backoff; one index per
        observation.
        """
        idx = np.asarray(object_indices, dtype=np.intp)
        if idx.ndim != 1 or idx.size == 0:
            raise ValueError("room_posterior_vector needs a non-empty 1-d sequence of indices")
        if idx.min() < 0 or idx.max() >= len(self._objects):
            raise ValueError(
                f"object indices must be in [0, {len(self._objects)}), got {idx.tolist()}"
            )
        log_prior = self._log_prior.get(prior)
        if log_prior is None:
            _check_choice(prior, _POSTERIOR_PRIORS, "prior")
        scores = self._log_likelihood_t[idx].sum(axis=0)
        scores += log_prior
        scores -= scores.max()
        np.exp(scores, out=scores)
        scores /= scores.sum()
        return scores

    def most_likely_room(self, objects: Sequence[str], prior: str = "uniform") -> str:
        """The argmax of :meth:`room_posterior` (ties go to the room that sorts first)."""
        return self.room_posterior(objects, prior=prior).most_likely

    def typical_objects(self, room: str) -> tuple[str, ...]:
        """Object classes whose most likely room (by :meth:`bayes_probability_given`)
        is ``room``, most probable first (ties by name)."""
        return self._typical[self._rooms[self._room(room)]]

    # ------------------------------------------------------------------ pgmpy

    def bayesian_network(self, prior: str = "uniform"):
        """A new pgmpy ``DiscreteBayesianNetwork``: Room → one binary child per object.

        CPDs: P(Room) is uniform or n(r)/N; P(o = 1 | r) = P̂(o | r). The Room node is
        named ``"Room"`` (``"Room_"`` if an object class is called ``Room``).
        """
        from wrra.kb.bayesnet import build_network

        _check_choice(prior, _POSTERIOR_PRIORS, "prior")
        weights = (
            np.full(len(self._rooms), 1.0 / len(self._rooms))
            if prior == "uniform"
            else self._empirical
        )
        return build_network(self._rooms, self._objects, self._likelihood, weights)

    def _posterior_pgmpy(
        self, objects: Sequence[str], indices: list[int], prior: str
    ) -> list[float]:
        from wrra.kb.bayesnet import query_posterior, room_node_name, variable_elimination

        if len(set(indices)) != len(indices):
            used = [self._objects[j] for j in indices]
            repeated = sorted({u for u in used if used.count(u) > 1})
            raise ValueError(
                "the pgmpy engine observes each object class at most once; repeated "
                f"(after backoff): {', '.join(repeated)}; use engine='numpy' for repeats"
            )
        cached = self._networks.get(prior)
        if cached is None:
            network = self.bayesian_network(prior)
            cached = (variable_elimination(network), room_node_name(self._objects))
            self._networks[prior] = cached
        inference, room = cached
        return query_posterior(inference, room, [self._objects[j] for j in indices], self._rooms)

    def __repr__(self) -> str:
        return (
            f"OmicsKB({self._n} entries, {len(self._rooms)} rooms, "
            f"{len(self._objects)} objects, lam={self._lam})"
        )


def _counts_graph(listing, rooms, objects, table):
    import rdflib
    from rdflib.namespace import RDF

    ns = rdflib.Namespace(KNOWROB_OLD)
    graph = rdflib.Graph()
    graph.bind("knowrob", KNOWROB_OLD)
    n = 0
    for room in listing:
        i = rooms.index(room)
        for j, obj in enumerate(objects):
            for _ in range(int(table[i, j])):
                entry = ns[f"OmicsLocations-{n}"]
                graph.add((entry, RDF.type, ns.OmicsLocations))
                graph.add((entry, ns.subject, ns[obj]))
                graph.add((entry, ns.object, ns[room]))
                n += 1
    return graph


def shipped_files(folder: str | os.PathLike[str] | None = None) -> tuple[Path, ...]:
    """The knowledge-base files of the shipped home knowledge (``data/omics/``)."""
    if folder is None:
        from wrra._data import data_dir

        try:
            folder = data_dir() / "omics"
        except FileNotFoundError as exc:
            raise KnowledgeBaseError(str(exc)) from exc
    path = Path(folder)
    files = sorted(p for p in path.glob("*") if p.suffix.lower() in _SHIPPED_SUFFIXES)
    if not files:
        raise KnowledgeBaseError(f"{path}: no knowledge-base files (*.rdf, *.owl, *.ttl) found")
    return tuple(files)


@functools.lru_cache(maxsize=8)
def _load_shipped(wrra_data: str | None, lam: float) -> OmicsKB:
    # Keyed by $WRRA_DATA (which moves the data folder) and λ. lru_cache keeps no
    # exceptions, so a failed load is retried on the next call.
    kb = OmicsKB.from_rdf(*shipped_files(), lam=lam)
    kb._shipped_key = (wrra_data, lam)
    return kb
