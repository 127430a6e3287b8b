"""One build step pyproject.toml cannot state: the grammars and the examples are copied into the package.

`grammars/*.lark` and `examples/*.agcl` (top level) stay their only source; the build puts a copy in
`agcl_dsl/grammars/` and `agcl_dsl/examples/`, so a wheel or a non-editable install can parse
(`agcl_dsl.parser` finds the grammars there with importlib.resources, and in a source checkout or an editable
install at the top level) and `gym.make(id)` finds the example whose target it builds
(`agcl_dsl.environments.example_path`). Everything else about the package is in pyproject.toml.
"""

from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent


class BuildWithGrammars(build_py):
    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return  # an editable install reads the top-level grammars/
        for source, pattern in (("grammars", "*.lark"), ("examples", "*.agcl")):
            target = Path(self.build_lib) / "agcl_dsl" / source
            self.mkpath(str(target))
            for path in sorted((ROOT / source).glob(pattern)):
                self.copy_file(str(path), str(target / path.name))


setup(cmdclass={"build_py": BuildWithGrammars})
