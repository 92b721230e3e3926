"""What a result records of the code that computed it, and the check a resumed run makes against it."""
import torch_proxpi.mppi  # noqa: F401  (a project module this process has imported)
from torch_proxpi.app.provenance import code_identity, code_unchanged, config_hash


def test_the_identity_names_every_imported_project_module_by_name_with_its_source_hash():
    identity = code_identity()
    modules = identity["modules"]
    assert "torch_proxpi.mppi" in modules and "torch_proxpi.app.provenance" in modules
    assert all(name == "torch_proxpi" or name.startswith("torch_proxpi.") for name in modules)
    assert all(len(sha) == 64 for sha in modules.values())
    assert identity["sha256"] == config_hash(modules)


def test_unchanged_sources_pass_and_any_other_source_or_no_record_fails():
    identity = code_identity()
    assert code_unchanged(identity)
    edited = {**identity, "modules": {**identity["modules"], "torch_proxpi.mppi": "0" * 64}}
    assert not code_unchanged(edited)
    assert not code_unchanged({"sha256": "x", "modules": {"torch_proxpi.no_such_module": "0" * 64}})
    assert not code_unchanged(None) and not code_unchanged({})
