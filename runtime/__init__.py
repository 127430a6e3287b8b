"""AGCL's runtime: trains DQN agents through a compiled plan (plan.json) on gymnasium environments."""
