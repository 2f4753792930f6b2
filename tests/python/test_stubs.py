"""The type stubs (recal/__init__.pyi) and docstrings: what editors and help() show is the module as it is."""

import ast
import inspect
import pydoc
import re
from pathlib import Path

import pytest

import recal

PACKAGE = Path(recal.__file__).resolve().parent
STUB = ast.parse((PACKAGE / "__init__.pyi").read_text())
ALIASES = {"ArrayLike", "Matrix4"}


def stub_definitions():
    return {node.name: node for node in STUB.body if isinstance(node, (ast.ClassDef, ast.FunctionDef))}


def stub_parameters(function):
    args = function.args
    return [a.arg for a in args.posonlyargs + args.args + args.kwonlyargs]


def runtime_parameters(function):
    """Parameter names from pybind11's signature line ("name(a: int, *, b: str = 'x') -> T")."""
    first = function.__doc__.splitlines()[0]
    inside = first[first.index("(") + 1:first.rindex(") ->")]
    names = []
    for part in re.split(r",\s*(?![^\[\]()]*[\])])", inside):
        name = part.split(":")[0].strip()
        if name and name != "*":
            names.append(name)
    return names


def test_the_package_is_typed_and_the_stub_names_every_public_name():
    assert (PACKAGE / "py.typed").exists()
    defined = set(stub_definitions()) | {t.id for n in STUB.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    assert set(recal.__all__) <= defined, set(recal.__all__) - defined
    for name in defined - ALIASES - {"_JsonResult", "__version__"}:
        assert hasattr(recal, name), name


@pytest.mark.parametrize("name", [n for n, d in stub_definitions().items() if isinstance(d, ast.FunctionDef)])
def test_functions_take_the_parameters_the_stub_names(name):
    assert stub_parameters(stub_definitions()[name]) == runtime_parameters(getattr(recal, name))


@pytest.mark.parametrize("name", [n for n, d in stub_definitions().items() if isinstance(d, ast.ClassDef)])
def test_classes_have_the_methods_and_attributes_the_stub_names(name):
    cls = getattr(recal, name, None) or getattr(recal._recal, name)
    for item in stub_definitions()[name].body:
        if isinstance(item, ast.FunctionDef):
            assert hasattr(cls, item.name), f"{name}.{item.name}"
            member = inspect.getattr_static(cls, item.name)
            if isinstance(member, property) or item.name.startswith("__") and item.name != "__init__":
                continue
            function = member.__func__ if isinstance(member, staticmethod) else getattr(cls, item.name)
            stub = stub_parameters(item)
            runtime = runtime_parameters(function)
            assert stub == runtime, f"{name}.{item.name}: stub {stub}, module {runtime}"
        elif isinstance(item, ast.AnnAssign) and not name.endswith(("Result", "Observation")) and name != "Error":
            assert hasattr(cls, item.target.id), f"{name}.{item.target.id}"


def test_the_json_fields_the_stub_names_are_in_the_results(bumped_cell):
    scenario, _ = bumped_cell
    reference, current = scenario.reference.frames[0], scenario.current.frames[0]
    recalibrator = recal.Recalibrator(reference.depth, reference.ir, scenario.reference.calibration)
    results = {"RecalibrationResult": recalibrator.recalibrate(current.depth, current.ir),
               "MonitorObservation": recal.BumpMonitor(recalibrator.reference).observe(current.depth)}
    for name, result in results.items():
        for item in stub_definitions()[name].body:
            if isinstance(item, ast.AnnAssign):
                assert item.target.id in result, f"{name}.{item.target.id}"
                getattr(result, item.target.id)
        with pytest.raises(AttributeError, match="keys()"):
            result.no_such_field


def test_help_shows_the_documentation():
    text = pydoc.render_doc(recal.register, renderer=pydoc.plaintext)
    assert "max_correspondence_distance" in text and "T_target_source" in text and "[m]" in text
    for cls in (recal.Recalibrator, recal.BumpMonitor, recal.Calibration, recal.Recording):
        assert cls.__doc__ and len(cls.__doc__) > 40, cls
    assert "recal.Error" in recal.__doc__
