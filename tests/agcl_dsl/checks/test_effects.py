"""The effect-range rule: explore events from the target's initial state; an effect may not leave a range."""

from agcl_dsl.frontend import check_source

TEMPLATE = """\
task t
oomdp {{ class trees {{ env: int in [0, 4]; inv: int in [0, {inv_hi}]; }} }}
propositions {{ tree = {prop}; }}
objective F tree;
target {{ initial {{ trees.env = {env}; trees.inv = {inv}; }} }}
environment "agcl/Crafting-v0" {{ }}
"""


def codes(**values):
    text = TEMPLATE.format(**{"inv_hi": 4, "prop": "collect trees", "env": 4, "inv": 0, **values})
    return [d.code for d in check_source(text, "t.agcl").diagnostics]


def test_collect_is_fine_when_env_and_inv_share_the_range():
    assert codes() == []


def test_collect_overflows_when_the_inventory_starts_high():
    assert codes(inv=1) == ["E032"]
    assert codes(inv_hi=3) == ["E032"]


def test_a_precondition_can_rule_the_overflow_out():
    prop = 'event "chop" requires trees.env >= 1, trees.inv <= 3 effect trees.env -= 1, trees.inv += 1'
    assert codes(inv=1, prop=prop) == []


def test_decrement_below_the_range():
    assert codes(prop='event "drop" effect trees.inv -= 1') == ["E032"]


def test_assignment_outside_the_range():
    assert codes(prop='event "set" effect trees.inv = 9') == ["E032"]


def test_an_event_that_never_happens_is_a_warning():
    assert codes(env=0) == ["W003"]


def test_the_message_names_a_reachable_state():
    text = TEMPLATE.format(inv_hi=3, prop="collect trees", env=4, inv=0)
    (d,) = check_source(text, "t.agcl").diagnostics
    assert d.message == (
        "effect `trees.inv += 1` of proposition 'tree' can take trees.inv to 4, outside its range [0, 3]"
    )
    assert d.hints[0] == "reachable from the target's initial state: trees.env = 1, trees.inv = 3"
    assert d.hints[1] == "add a precondition such as `trees.inv <= 2`"
