"""The numeric kernels every training process runs on: pinned, so that a plan and seed give the same counts
on any x86-64 machine with AVX2, whatever the calling shell sets.

Interaction counts are chaotic in the float rounding of the DQN update: the same plan and seed reached its
threshold at 30,912, 38,960, 57,440 or 217,120 interactions when only the CPU kernel path changed. The
kernels that decide the rounding are chosen at run time from the CPU and the environment: ATen's vectorised
ops (`ATEN_CPU_CAPABILITY`), MKL's BLAS (`MKL_CBWR`, its conditional numerical reproducibility), oneDNN
(`ONEDNN_MAX_CPU_ISA`), numpy's SIMD loops (the envs' sin/cos/arctan2, `NPY_DISABLE_CPU_FEATURES`) and
the thread counts. `pin()` sets every one of them to the AVX2 level, overriding the caller's values: the
level of every x86-64 CPU sold since about 2015, so an AVX-512 machine runs the same kernels as an AVX2 one
(at no cost on AVX2 machines: docs/BENCHMARKS.md). It runs when the `runtime` package is imported, before
the runtime imports torch or numpy, so every process that trains (the CLI, the process pool's spawned
workers, Ray workers, which are also handed `pinned_env()`) starts pinned. `AGCL_KERNELS=native` leaves
the machine's own kernels (faster on AVX-512, counts not portable); a CPU without AVX2 and FMA, or one that
is not x86-64, runs native too.

The settings only take effect before the libraries first use them. `state()` reports what is in effect
(torch's capability, numpy's SIMD targets, the variables) with a fingerprint: a hash of a few seeded float
operations of the kind the update and the envs run, equal on two machines exactly when those kernels round
alike. results.json records it with `platform()`.
"""

from __future__ import annotations

import functools
import hashlib
import os
import platform as _platform
import sys
from dataclasses import dataclass
from typing import Annotated, Literal

from agcl_dsl.typedjson import AS_OBJECT, Doc

MODE_VARIABLE = "AGCL_KERNELS"
Mode = Literal["avx2", "native"]

PINNED: dict[str, str] = {
    "ATEN_CPU_CAPABILITY": "avx2",
    "MKL_CBWR": "AVX2,STRICT",
    "ONEDNN_MAX_CPU_ISA": "AVX2",
    # numpy's dispatch targets above AVX2 (numpy 2 names them X86_V4, AVX512_*; numpy 1, AVX512F, AVX512_*)
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL "
    "AVX512_SPR AVX512_KNL AVX512_KNM",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
}
REQUIRED_CPU_FLAGS = ("avx2", "fma")
REPORTED_CPU_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512bw", "avx512vl", "amx_tile")
NUMPY_ABOVE_AVX2 = ("X86_V4", "AVX512F", "AVX512_SKX", "AVX512_ICL", "AVX512_SPR")
VERSIONED = ("torch", "numpy", "scipy", "gymnasium", "pybullet", "agcl")

StrMap = Annotated[tuple[tuple[str, str], ...], AS_OBJECT]


@dataclass(frozen=True, slots=True)
class Kernels:
    """The numeric kernels a training process ran on (runtime.kernels)."""

    mode: Annotated[Mode, Doc("avx2: pinned to the AVX2 level; native: the machine's own kernels")]
    pinned: Annotated[bool, Doc("every pinned setting is in effect (false: a library was used before it)")]
    torch_cpu_capability: str
    torch_threads: int
    deterministic_algorithms: bool
    numpy_simd: Annotated[tuple[str, ...], Doc("numpy's SIMD dispatch targets in use")]
    env: Annotated[StrMap, Doc("the kernel variables as the process had them")]
    fingerprint: Annotated[str, Doc("hash of seeded float operations: equal where the kernels round alike")]


@dataclass(frozen=True, slots=True)
class Platform:
    """The machine and the library versions a run trained with."""

    system: str
    machine: str
    cpu: str
    cpu_flags: Annotated[tuple[str, ...], Doc("the CPU's vector extensions that bear on the kernels")]
    python: str
    versions: StrMap
    source_commit: Annotated[
        str, Doc("git commit of the source tree the runtime ran from (+dirty: with changes), or unknown")
    ]
    kernels: Kernels


@functools.cache
def _cpuinfo(field: str) -> str | None:
    """The first value of `field` in /proc/cpuinfo (None where there is none); read once per field."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith(field):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


def cpu_flags() -> frozenset[str]:
    """The CPU's flags from /proc/cpuinfo (empty where there is none)."""
    return frozenset((_cpuinfo("flags") or "").split())


def cpu_name() -> str:
    return _cpuinfo("model name") or _platform.processor() or _platform.machine()


def mode() -> Mode:
    """avx2 unless AGCL_KERNELS=native, the machine is not x86-64, or its CPU lacks AVX2 or FMA."""
    if os.environ.get(MODE_VARIABLE, "avx2") == "native":
        return "native"
    if _platform.machine().lower() not in ("x86_64", "amd64"):
        return "native"
    return "avx2" if set(REQUIRED_CPU_FLAGS) <= cpu_flags() else "native"


def pinned_env() -> dict[str, str]:
    """The variables a training process must start with (empty in native mode)."""
    return dict(PINNED) if mode() == "avx2" else {}


def pin() -> None:
    """Sets the pinned variables in this process's environment (inherited by the processes it starts)."""
    os.environ.update(pinned_env())


def configure() -> None:
    """What every training process does once it has torch: pinned variables (in case this process was not
    started through the `runtime` package), one thread, deterministic algorithms."""
    pin()
    import torch

    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)


def state() -> Kernels:
    """The kernels in effect in this process."""
    import torch
    from numpy._core._multiarray_umath import __cpu_features__  # numpy >= 2

    simd = tuple(sorted(f for f, on in __cpu_features__.items() if on and f.startswith(("X86_V", "AVX512"))))
    capability = torch.backends.cpu.get_cpu_capability()
    m = mode()
    pinned = m == "avx2" and (
        capability == "AVX2"
        and not any(f in simd for f in NUMPY_ABOVE_AVX2)
        and all(os.environ.get(k) == v for k, v in PINNED.items())
    )
    return Kernels(
        mode=m,
        pinned=pinned,
        torch_cpu_capability=capability,
        torch_threads=torch.get_num_threads(),
        deterministic_algorithms=torch.are_deterministic_algorithms_enabled(),
        numpy_simd=simd,
        env=tuple(sorted((k, os.environ[k]) for k in PINNED if k in os.environ)),
        fingerprint=fingerprint(),
    )


def fingerprint() -> str:
    """sha256 (16 hex digits) of seeded float32 matmuls, ReLU, sums and square roots (the update's ops) and
    float64 sin, cos and arctan2 (the robot envs'), computed here."""
    import numpy as np
    import torch

    g = torch.Generator().manual_seed(0)
    x = torch.randn(128, 42, generator=g)
    w1, w2 = torch.randn(64, 42, generator=g), torch.randn(6, 64, generator=g)
    q = torch.relu(torch.addmm(torch.zeros(64), x, w1.t())) @ w2.t()
    parts = [q.numpy().tobytes(), (q.square().sum() / q.numel()).sqrt().numpy().tobytes()]
    a = np.linspace(-7.0, 7.0, 1001)
    parts += [np.sin(a).tobytes(), np.cos(a).tobytes(), np.arctan2(a, a[::-1] + 0.5).tobytes()]
    return hashlib.sha256(b"".join(parts)).hexdigest()[:16]


def versions() -> tuple[tuple[str, str], ...]:
    from importlib import metadata

    out = []
    for name in VERSIONED:
        try:
            out.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            out.append((name, "not installed"))
    return tuple(sorted(out))


def source_commit() -> str:
    """The git commit of the checkout this package was imported from, "+dirty" when it has changes."""
    import subprocess

    here = os.path.dirname(os.path.abspath(__file__))
    try:
        head = subprocess.run(
            ["git", "-C", here, "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", here, "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head + ("+dirty" if dirty else "") if head else "unknown"


def platform() -> Platform:
    """This machine, the versions and the kernels in effect."""
    flags = cpu_flags()
    return Platform(
        system=f"{_platform.system()} {_platform.release()}",
        machine=_platform.machine(),
        cpu=cpu_name(),
        cpu_flags=tuple(f for f in REPORTED_CPU_FLAGS if f in flags),
        python=sys.version.split()[0],
        versions=versions(),
        source_commit=source_commit(),
        kernels=state(),
    )
