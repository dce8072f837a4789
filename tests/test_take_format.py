"""The take format's Python reference: the shared vectors file is current and every variant in it is
refused with its message; canonical text with JavaScript's number formatting; JSON problems named."""

from __future__ import annotations

import json
import math
import random

import pytest

from server.take_format import (
    VECTORS_GENERATOR,
    VECTORS_PATH,
    TakeFormatError,
    js_number,
    apply_variant,
    build_vectors,
    json_problem,
    parse_take,
    render_vectors,
    serialize_take,
    to_json,
    validate_take,
)


@pytest.fixture(scope="module")
def vectors():
    return json.loads(VECTORS_PATH.read_text(encoding="utf-8"))


def test_vectors_file_is_current():
    assert VECTORS_PATH.read_text(encoding="utf-8") == render_vectors(build_vectors()), f"tests/vectors/take_v1.json is stale: run `{VECTORS_GENERATOR}`"


def test_valid_take_reads_and_writes_the_reference_text(vectors):
    take = parse_take(vectors["serialized"])
    assert take == vectors["take"]
    assert serialize_take(take) == vectors["serialized"]
    # Key order and unknown keys in the input do not change the output.
    shuffled = dict(reversed(list(json.loads(vectors["serialized"]).items())), extra="ignored")
    assert serialize_take(parse_take(json.dumps(shuffled, indent=2))) == vectors["serialized"]


def test_every_invalid_variant_is_refused_with_its_message(vectors):
    assert len(vectors["invalid"]) >= 30
    for variant in vectors["invalid"]:
        with pytest.raises(TakeFormatError) as err:
            parse_take(apply_variant(vectors["take"], vectors["serialized"], variant))
        assert variant["error"] in str(err.value), variant["name"]


def test_nan_handed_over_in_memory_is_named_by_frame_and_field(vectors):
    take = json.loads(json.dumps(vectors["take"]))
    take["frames"][3]["rigBlendshapes"][4] = math.inf
    with pytest.raises(TakeFormatError, match=r"^frame 3: rigBlendshapes\[4\] is infinite; values must be finite$"):
        validate_take(take)
    take["frames"][3]["rigBlendshapes"][4] = True  # a boolean is not a number here, as in JavaScript
    with pytest.raises(TakeFormatError, match=r"rigBlendshapes\[4\] must be a number, not a boolean"):
        validate_take(take)


@pytest.mark.parametrize(
    ("value", "js"),
    [
        (0.0, "0"), (-0.0, "0"), (1.0, "1"), (-1.0, "-1"), (0.1, "0.1"), (1e-05, "0.00001"), (-3e-05, "-0.00003"),
        (1.5e-07, "1.5e-7"), (1e16, "10000000000000000"), (1e21, "1e+21"), (1.2345e22, "1.2345e+22"),
        (123.456, "123.456"), (5e-324, "5e-324"), (7, "7"), (33.333, "33.333"),
    ],
)  # fmt: skip
def test_numbers_are_written_as_javascript_writes_them(value, js):
    assert js_number(value) == js
    assert to_json([value, value]) == f"[{js},{js}]"


def test_number_lists_match_the_one_at_a_time_formatter():
    rng = random.Random(0)
    values = [round(rng.uniform(-1, 1) * 10 ** rng.randint(-8, 18), rng.randint(0, 9)) for _ in range(5000)]
    assert to_json(values) == "[" + ",".join(js_number(v) for v in values) + "]"
    assert all(float(s) == v for s, v in zip(to_json(values)[1:-1].split(","), values, strict=True))


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ('{"a":[1,2,{"b":"c\\u00e9"}],"d":-1.5e-3}', None),
        ("[1,2", ("end", 4, "")),
        ('"abc', ("end", 4, "")),
        ("[33.", ("end", 4, "")),
        ('{"tMs":NaN}', ("constant", 7, "NaN")),
        ("[1,-Infinity]", ("constant", 3, "-Infinity")),
        ('{"a":1,}', ("char", 7, "")),
        ('{"a":1}x', ("char", 7, "")),
    ],
)
def test_json_problems_are_found_like_the_browser_finds_them(text, problem):
    # The same cases as web/src/takes/validate.test.ts.
    assert json_problem(text) == problem


def test_the_bench_command_times_a_long_take_it_can_read_back(capsys):
    from server.take_format import main
    from server.take_format.bench import long_take

    take = long_take(40)
    assert len(validate_take(take)["frames"]) == 40  # the benchmark's take is a valid take
    assert main(["bench", "--frames", "40", "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    assert "take of 40 frames" in out and "parse_take" in out and "MB/s" in out
    with pytest.raises(SystemExit):
        main(["bench", "--frames", "0"])
    assert "--frames and --repeat must be at least 1" in capsys.readouterr().err
