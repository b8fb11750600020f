"""Build hook of ``pip install ./Python`` (the metadata is in pyproject.toml).

The web viewer's built bundle lives beside the package in the checkout (``Web/dist``); this copies
it into the installed package as ``raf/web`` so that ``raf serve`` works from an installation.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

WEB_DIST = Path(__file__).resolve().parent.parent / "Web" / "dist"


class BuildWithViewer(build_py):
    def run(self):
        super().run()
        if (WEB_DIST / "index.html").is_file():
            target = Path(self.build_lib) / "raf" / "web"
            if target.exists():
                shutil.rmtree(target)
            shutil.copytree(WEB_DIST, target)


setup(cmdclass={"build_py": BuildWithViewer})
