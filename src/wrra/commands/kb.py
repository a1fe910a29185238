"""``wrra kb query OBJ [OBJ ...]``: KnowRob-style queries on the knowledge base.

For each object the paper's listing of ``bayes_probability_given`` (one
``Room = 'knowrob.owl#Kitchen'`` / ``Pr = 0.1031101853182014 ;`` pair per room), then
the combined posterior by the product rule and the most likely room.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Mapping, Sequence

from wrra.errors import CommandError, WrraError
from wrra.kb import OmicsKB
from wrra.kb.names import listing_name

__all__ = ["add_arguments", "format_listing", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="kb_command", metavar="SUBCOMMAND")
    sub.required = True
    query = sub.add_parser(
        "query",
        help="P(room | object) for each object, and the combined posterior",
        description="P(room | object) for each object (KnowRob's bayes_probability_given), "
        "then P(room | all objects) by the paper's product rule.",
    )
    query.add_argument("objects", nargs="+", metavar="OBJ", help="object class, e.g. Sofa")
    query.add_argument(
        "--rdf",
        action="extend",
        nargs="+",
        metavar="FILE",
        help="OMICS RDF/XML or Turtle files to load instead of the shipped knowledge",
    )
    query.add_argument("--lam", type=float, default=0.5, help="Lidstone λ in (0, 1] (0.5)")
    query.add_argument(
        "--prior",
        choices=("uniform", "empirical"),
        default="uniform",
        help="room prior of the combined posterior (uniform, as in the paper)",
    )
    query.add_argument("--json", action="store_true", help="print JSON instead of text")


def format_listing(probs: Mapping[str, float], rooms: Sequence[str]) -> list[str]:
    """The paper's listing lines: ``Room = 'knowrob.owl#R'`` / ``Pr = p ;`` per room."""
    lines = []
    for room in rooms:
        lines.append(f"Room = '{listing_name(room)}'")
        lines.append(f"Pr = {probs[room]!r} ;")
    return lines


def _query(args: argparse.Namespace) -> dict:
    kb = OmicsKB.from_rdf(*args.rdf, lam=args.lam) if args.rdf else OmicsKB.load(lam=args.lam)
    order = kb.room_listing_order
    per_object = []
    for obj in args.objects:
        dist = kb.bayes_probability_given(obj)
        (resolution,) = dist.resolutions
        per_object.append(
            {
                "object": resolution.requested,
                "used": resolution.used,
                "backed_off": resolution.backed_off,
                "probabilities": {room: dist[room] for room in order},
            }
        )
    posterior = kb.room_posterior(args.objects, prior=args.prior)
    return {
        "objects": per_object,
        "prior": args.prior,
        "posterior": {room: posterior[room] for room in order},
        "most_likely_room": posterior.most_likely,
    }


def _text(result: dict) -> str:
    lines: list[str] = []
    for item in result["objects"]:
        header = (
            "?- bayes_probability_given(knowrob:'OmicsLocations', Room, "
            f"knowrob:'{item['used']}', Pr)."
        )
        if item["backed_off"]:
            header += f"  % {item['object']} has no facts: its ancestor {item['used']} answers"
        lines.append(header)
        probs = item["probabilities"]
        lines += format_listing(probs, list(probs))
        lines.append("")
    names = ", ".join(item["object"] for item in result["objects"])
    lines.append(f"% P(Room | {names}), {result['prior']} prior, product rule:")
    posterior = result["posterior"]
    lines += format_listing(posterior, list(posterior))
    lines.append(f"most likely room: {result['most_likely_room']}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    try:
        result = _query(args)
    except (WrraError, ValueError) as exc:
        raise CommandError(" ".join(str(exc).split())) from exc
    print(json.dumps(result, indent=2) if args.json else _text(result))
    return 0
