"""GSRS: the target learned alone with potential-based reward shaping from the DFA (Camacho et al. 2017,
"Non-Markovian rewards expressed in LTL: guiding search via reward shaping"; Ng, Harada & Russell 1999).

It is scratch's run with one change: the target's spec carries `DistanceShaping(config.gamma)`, so
`runtime.train.make_product_env` wraps its product and the learner trains on r + F, with
F = γ·φ(ω′) − φ(ω) and φ(ω) = −goal_reward · d(ω)/d_max from the DFA distance to acceptance
(runtime/shaping.py states the potential, the dead-end and terminal conventions and the scale). Same env,
product, DQN, seed, budget and threshold as scratch, through the same `train_task`; success, episode returns
and the threshold are the unshaped task's. The method's registry entry (`runtime.baselines.METHODS`) trains
the one job built here (`job`) and reports it as it reports scratch's.

Simplifications: φ depends on the DFA node only (no term from the env state), linearly in the fewest letters
to acceptance over the letters the env can produce, scaled so that the whole drop from the farthest live
node to the goal equals the goal reward; dead ends and terminal transitions follow runtime/shaping.py; γ in F
is the learner's γ. Nothing else of the automaton (edge weights, how hard a letter is to produce) is used.
"""

from __future__ import annotations

from agcl_dsl.plan import Plan
from runtime.baselines.target import target_job
from runtime.dqn import DQNConfig
from runtime.executor import RunSettings
from runtime.shaping import DistanceShaping
from runtime.train import TaskJob


def job(plan: Plan, settings: RunSettings, config: DQNConfig) -> TaskJob:
    """The one task the method trains: the target, shaped."""
    return target_job(plan, settings, config, DistanceShaping(config.gamma))
