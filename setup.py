"""Package discovery for the design card's top-level folders (everything else is in pyproject.toml).

tasks/, priors/, hardware/ and conf/ import as torch_proxpi.tasks / .priors / .hardware / .conf, so
nothing generic such as `tasks` lands in site-packages. Every folder with an __init__.py under them
is found here, so a new subpackage can never silently leave the wheel.
"""
from setuptools import find_packages, setup

ROOTS = {
    "torch_proxpi": "torch_proxpi",
    "torch_proxpi.tasks": "tasks",
    "torch_proxpi.priors": "priors",
    "torch_proxpi.hardware": "hardware",
    "torch_proxpi.conf": "conf",
}

packages = [name for prefix, folder in ROOTS.items()
            for name in [prefix, *(f"{prefix}.{sub}" for sub in find_packages(folder))]]

setup(packages=packages, package_dir={name: folder for name, folder in ROOTS.items()})
