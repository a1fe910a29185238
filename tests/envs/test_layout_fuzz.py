"""Fuzzing the layout reader: any input gives a layout or a ``LayoutError`` whose every
fault names its place, never another exception."""

from __future__ import annotations

import copy
import json
import re

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_layout import KB, base

from wrra.envs.layout import HouseLayout
from wrra.envs.presets import preset_path
from wrra.errors import LayoutError
from wrra.jsonfile import parse_json

TOP = ("name", "target", "start", "rooms", "doors", "objects")
# A JSON path: ``$`` or a field, then ``[3]``, ``.field`` or ``["odd key"]`` steps.
PLACE = re.compile(r'^(?P<root>\$|[A-Za-z_]\w*)(\[\d+\]|\.[A-Za-z_]\w*|\["(?:[^"\\]|\\.)*"\])*: \S')

json_scalars = (
    st.none()
    | st.booleans()
    | st.integers(-(10**30), 10**30)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=6)
)
json_values = st.recursive(
    json_scalars,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=5), inner, max_size=4)
    ),
    max_leaves=12,
)


def _places(value, prefix=()):
    """Every (container, key) place inside a JSON value."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield value, k
            yield from _places(v, (*prefix, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield value, i
            yield from _places(v, (*prefix, i))


def paper() -> dict:
    return json.loads(preset_path("paper").read_text(encoding="utf-8"))


@st.composite
def mutated_layouts(draw, original=base):
    data = copy.deepcopy(original())
    added: list[str] = []
    for _ in range(draw(st.integers(1, 4))):
        places = list(_places(data))
        if not places:
            break
        container, key = places[draw(st.integers(0, len(places) - 1))]
        action = draw(st.sampled_from(["replace", "delete", "add", "number"]))
        if action == "replace":
            container[key] = draw(json_values)
        elif action == "delete":
            del container[key]
        elif action == "number":
            container[key] = draw(
                st.sampled_from([1e308, -1e308, 1e17, 10**400, -0.0, 1e-300, 0.6, 0])
            )
        elif isinstance(container, dict):
            new = draw(st.text(min_size=1, max_size=5))
            container[new] = draw(json_values)
            if container is data:
                added.append(new)
        else:
            container.append(draw(json_values))
    return data, added


def assert_faults_name_places(error: LayoutError, roots: set[str] | None, prefix: str = "") -> None:
    """Every fault starts with ``prefix`` and a JSON path whose root is in ``roots``
    (any root when ``None``)."""
    assert error.faults and str(error) == "\n".join(error.faults)
    for fault in error.faults:
        assert fault.startswith(prefix), fault
        m = PLACE.match(fault[len(prefix) :])
        assert m, fault
        assert roots is None or m.group("root") in roots, fault


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=mutated_layouts())
def test_mutated_layouts_give_a_layout_or_faults_with_places(case):
    data, added = case
    try:
        layout = HouseLayout.from_json(data, kb=KB)
    except LayoutError as exc:
        assert_faults_name_places(exc, {"$", *TOP, *added})
    else:  # whatever was accepted survives a round trip
        assert HouseLayout.from_json(layout.to_json(), kb=KB) == layout


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=mutated_layouts(original=paper))
def test_mutated_paper_house_with_the_shipped_kb(case):
    data, added = case
    try:
        HouseLayout.from_json(data)
    except LayoutError as exc:
        assert_faults_name_places(exc, {"$", *TOP, *added})


@settings(max_examples=150, deadline=None)
@given(case=mutated_layouts(), cut=st.integers(0, 2000), noise=st.binary(max_size=8))
def test_mutated_files_give_faults_with_the_file_and_the_place(tmp_path_factory, case, cut, noise):
    data, _ = case
    text = json.dumps(data).encode("utf-8")
    cut = min(cut, len(text))
    path = tmp_path_factory.mktemp("fuzz") / "house.json"
    path.write_bytes(text[:cut] + noise + text[cut:])
    try:
        HouseLayout.from_json(path, kb=KB)
    except LayoutError as exc:
        for fault in exc.faults:
            assert fault.startswith(f"{path}: "), fault
        try:
            parse_json(path.read_bytes(), str(path), LayoutError)
        except LayoutError:
            return  # the strict JSON reader's own fault: it names the file and the spot
        # Noise may have renamed a field, so any root will do here.
        assert_faults_name_places(exc, None, prefix=f"{path}: ")


@settings(max_examples=100, deadline=None)
@given(content=st.binary(max_size=200))
def test_random_bytes_are_layout_errors(tmp_path_factory, content):
    path = tmp_path_factory.mktemp("bytes") / "noise.json"
    path.write_bytes(content)
    try:
        HouseLayout.from_json(path, kb=KB)
    except LayoutError as exc:
        assert all(f.startswith(f"{path}: ") for f in exc.faults)
    else:  # pragma: no cover - random bytes are never a house
        raise AssertionError("random bytes validated as a house")
