"""The type stubs of the extension (`meshfilter/_core.pyi`) name the same
functions and parameters, in the same order and kinds, as the extension
itself: a parameter added to the Rust binding but not to the stubs fails
here."""

import ast
import importlib
import inspect
import pathlib

import meshfilter  # noqa: F401 - loads the extension

CORE = importlib.import_module("meshfilter._core")
STUBS = pathlib.Path(meshfilter.__file__).with_name("_core.pyi")


def stub_signatures():
    tree = ast.parse(STUBS.read_text())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            a = node.args
            positional = [p.arg for p in a.posonlyargs + a.args]
            keyword = [p.arg for p in a.kwonlyargs]
            out[node.name] = (positional, keyword)
    return out


def extension_signatures():
    out = {}
    for name in dir(CORE):
        f = getattr(CORE, name)
        if name.startswith("_") or isinstance(f, type) or not callable(f):
            continue
        params = inspect.signature(f).parameters.values()
        positional = [p.name for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
        keyword = [p.name for p in params if p.kind == p.KEYWORD_ONLY]
        out[name] = (positional, keyword)
    return out


def test_the_stubs_match_the_extension():
    stubs, ext = stub_signatures(), extension_signatures()
    assert sorted(stubs) == sorted(ext)
    for name in ext:
        assert stubs[name] == ext[name], name


def test_the_typed_knobs_are_the_librarys_knobs():
    # A knob of the library missing from the Python layer's typed list (or
    # one the library no longer has) fails here.
    library = [k["name"] for k in meshfilter.knobs()]
    assert sorted(meshfilter.DenoiseKnobs.__annotations__) == sorted(library)
    assert set(meshfilter.NORMAL_KNOBS) <= set(library)
    # The docstring lists every knob with the library's own line on it.
    for name in library:
        assert f"    {name}\n" in meshfilter.denoise.__doc__, name
