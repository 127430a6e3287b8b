"""AGCL's runtime: trains DQN agents through a compiled plan (plan.json) on gymnasium environments.

Importing it pins the numeric kernels of this process and the processes it starts (`runtime.kernels.pin`),
before any of its modules imports torch or numpy, so the same plan and seed give the same counts anywhere.
"""

from runtime import kernels as _kernels

_kernels.pin()
