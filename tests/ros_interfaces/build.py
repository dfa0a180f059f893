"""Generate and build a ROS interface package from the ``.msg``, ``.srv`` and ``.action`` files beside this script.

    python tests/ros_interfaces/build.py OUT_DIR [PACKAGE [SOURCE_DIR]]

PACKAGE defaults to nav2_msgs (its planner actions); its definitions are in
``tests/ros_interfaces/PACKAGE/{msg,srv,action}/`` (or SOURCE_DIR, e.g. one
nav2 release's ``nav2_msgs_humble``).

The ROS 2 wheels bring the rosidl generators (rosidl_adapter, rosidl_cli,
rosidl_generator_c/py, the C type supports) with their templates, headers and
libraries, but no ament/colcon build: this script does what
``rosidl_generate_interfaces`` would for a C/Python interface package. It
translates the ``.action`` files to IDL, generates the C structs, the Fast DDS
and introspection type supports, the type support dispatch and the Python
module, and compiles them with the system's C and C++ compilers into
``OUT_DIR/lib`` (the shared libraries) and ``OUT_DIR/python/PACKAGE`` (the
package). A process uses it with ``OUT_DIR/python`` on ``sys.path`` and
``OUT_DIR/lib`` on ``LD_LIBRARY_PATH`` (the dispatch opens the type support
libraries by name when a type is first used), or, in a process already
running, with them loaded first (:func:`preload`).

:func:`build` raises :class:`BuildUnavailable` naming what is missing (a
compiler, a generator, a header) so that tests can skip with the reason.
"""

from __future__ import annotations

import concurrent.futures
import os
import pathlib
import shutil
import subprocess
import sys
import sysconfig

HERE = pathlib.Path(__file__).resolve().parent
PACKAGE = "nav2_msgs"
KINDS = ("msg", "srv", "action")
#: Interface packages the definitions here use, each a wheel with headers and libraries.
DEPENDENCIES = ("action_msgs", "builtin_interfaces", "geometry_msgs", "nav_msgs", "service_msgs", "std_msgs",
                "unique_identifier_msgs")
RUNTIME = ("rosidl_runtime_c", "rosidl_typesupport_interface", "rosidl_typesupport_c",
           "rosidl_typesupport_fastrtps_c", "rosidl_typesupport_fastrtps_cpp", "rosidl_runtime_cpp",
           "rosidl_typesupport_introspection_c", "rosidl_dynamic_typesupport",
           "rcutils", "rmw", "fastcdr")


class BuildUnavailable(RuntimeError):
    """What this machine lacks to build the interface."""


def _prefix() -> pathlib.Path:
    try:
        import rosidl_generator_c  # noqa: F401
    except ImportError as exc:
        raise BuildUnavailable(f"the rosidl generator wheels are not importable ({exc})") from None
    # site-packages/rosidl_generator_c/__init__.py -> the prefix holding include/, lib/, share/
    return pathlib.Path(rosidl_generator_c.__file__).resolve().parents[4]


def _generate(out: pathlib.Path, prefix: pathlib.Path, package: str, source: pathlib.Path) -> pathlib.Path:
    os.environ.setdefault("AMENT_PREFIX_PATH", str(prefix))
    import rosidl_cli.entry_points as entry_points
    from rosidl_adapter.action import convert_action_to_idl
    from rosidl_adapter.msg import convert_msg_to_idl
    from rosidl_adapter.srv import convert_srv_to_idl
    from rosidl_cli.command.generate.api import generate

    convert = {"msg": convert_msg_to_idl, "srv": convert_srv_to_idl, "action": convert_action_to_idl}
    # Each generator wheel is registered twice (egg-info and dist-info): the same entry point,
    # which rosidl_cli refuses as a duplicate when strict.
    lookup = entry_points.get_entry_points
    entry_points.get_entry_points = lambda group, *, specs=None, strict=False: lookup(group, specs=specs)
    try:
        idl_dir = out / "idl"
        idls = []
        for kind in KINDS:
            for f in sorted((source / kind).glob(f"*.{kind}")):
                (idl_dir / kind).mkdir(parents=True, exist_ok=True)
                convert[kind](source, package, pathlib.Path(kind) / f.name, idl_dir / kind)
                idls.append(f"{idl_dir}:{kind}/{f.stem}.idl")
        if not idls:
            raise BuildUnavailable(f"no .msg, .srv or .action files under {source}")
        gen = out / "gen"
        generate(package_name=package, interface_files=idls, include_paths=[str(prefix / "share")],
                 output_path=gen, types=["c", "py"], typesupports=["c", "fastrtps_c", "introspection_c"])
    finally:
        entry_points.get_entry_points = lookup
    return gen


def _compile(jobs: list[list[str]]) -> None:
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        for cmd, run in zip(jobs, pool.map(lambda c: subprocess.run(c, capture_output=True, text=True), jobs)):
            if run.returncode:
                raise RuntimeError(f"{' '.join(cmd[:3])} ... failed:\n{run.stderr[-3000:]}")


def build(out: pathlib.Path | str, package: str = PACKAGE, source: pathlib.Path | str | None = None) -> pathlib.Path:
    """Generate and compile ``package`` from ``source`` (default: the folder of that name here) into ``out``
    (done once: a finished build is reused); returns ``out``."""
    out = pathlib.Path(out).resolve()
    source = pathlib.Path(source) if source is not None else HERE / package
    done = out / "python" / package / "__init__.py"
    if done.exists():
        return out
    prefix = _prefix()
    for tool in ("cc", "c++"):
        if shutil.which(tool) is None:
            raise BuildUnavailable(f"no {tool} compiler on PATH")
    include = prefix / "include"
    missing = [p for p in (*DEPENDENCIES, *RUNTIME) if not (include / p).is_dir()]
    if missing:
        raise BuildUnavailable(f"no headers for {', '.join(missing)} under {include}")
    try:
        import numpy
    except ImportError as exc:
        raise BuildUnavailable(f"numpy is not importable ({exc})") from None
    gen = out / "gen" if (out / "gen" / "py").is_dir() else _generate(out, prefix, package, source)
    kinds = [k for k in KINDS if (gen / "py" / k).is_dir()]

    # One include tree PACKAGE/... holding the C, Fast DDS and introspection headers.
    inc = out / "include" / package
    for part in ("c", "fastrtps_c", "introspection_c"):
        shutil.copytree(gen / part, inc, dirs_exist_ok=True)
    includes = [f"-I{out / 'include'}", f"-I{include}", *(f"-I{include / p}" for p in (*DEPENDENCIES, *RUNTIME)),
                f"-I{sysconfig.get_paths()['include']}", f"-I{numpy.get_include()}"]
    lib = out / "lib"
    lib.mkdir(exist_ok=True)
    rpath = [f"-Wl,-rpath,{lib}", f"-Wl,-rpath,{prefix / 'lib'}", f"-L{lib}", f"-L{prefix / 'lib'}"]

    def deps(kind: str) -> list[str]:
        return [f"-l{d}__{kind}" for d in DEPENDENCIES]

    def shared(name: str, sources: list[pathlib.Path], libs: list[str], cxx: bool = False) -> list[str]:
        compiler = ["c++", "-std=c++17"] if cxx else ["cc", "-std=c11"]
        return [*compiler, "-shared", "-fPIC", "-O1", "-w", *includes, *map(str, sources), "-o", str(lib / name),
                f"-Wl,-soname,{pathlib.Path(name).name}", *rpath, *libs]

    def sources(part: str, pattern: str, detail: bool = True) -> list[pathlib.Path]:
        return sorted(f for k in kinds for f in (gen / part / k / ("detail" if detail else "")).glob(pattern))

    py_dir = gen / "py"
    generator_c = f"lib{package}__rosidl_generator_c.so"
    _compile([shared(generator_c, sources("c", "*.c"), [*deps("rosidl_generator_c"), "-lrosidl_runtime_c",
                                                         "-lrcutils"])])
    own_c = f"-l{package}__rosidl_generator_c"
    _compile([
        shared(f"lib{package}__rosidl_typesupport_fastrtps_c.so", sources("fastrtps_c", "*.cpp"),
               [own_c, *deps("rosidl_typesupport_fastrtps_c"), *deps("rosidl_generator_c"),
                "-lrosidl_typesupport_fastrtps_c", "-lrosidl_runtime_c", "-lfastcdr", "-lrmw", "-lrcutils"], cxx=True),
        shared(f"lib{package}__rosidl_typesupport_introspection_c.so", sources("introspection_c", "*.c"),
               [own_c, *deps("rosidl_typesupport_introspection_c"), *deps("rosidl_generator_c"),
                "-lrosidl_runtime_c", "-lrcutils"]),
        shared(f"lib{package}__rosidl_typesupport_c.so", sources("c", "*__type_support.cpp", detail=False),
               [own_c, *deps("rosidl_typesupport_c"), *deps("rosidl_generator_c"), "-lrosidl_typesupport_c",
                "-lrosidl_runtime_c", "-lrcutils"], cxx=True),
        shared(f"lib{package}__rosidl_generator_py.so", sources("py", "*_s.c", detail=False),
               [own_c, *deps("rosidl_generator_py"), *deps("rosidl_generator_c"), "-lrosidl_runtime_c",
                "-lrcutils"]),
    ])
    target = out / "python" / package
    for k in kinds:
        (target / k).mkdir(parents=True, exist_ok=True)
        for f in (py_dir / k).glob("*.py"):
            shutil.copy(f, target / k / f.name)
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    _compile([shared(f"../python/{package}/{package}_s__rosidl_typesupport_c{suffix}",
                     [py_dir / f"_{package}_s.ep.rosidl_typesupport_c.c"],
                     [f"-l{package}__rosidl_generator_py", f"-l{package}__rosidl_typesupport_c", own_c,
                      *deps("rosidl_generator_py"), *deps("rosidl_generator_c"), "-lrosidl_runtime_c",
                      "-lrcutils"])])
    (target / "__init__.py.tmp").write_text("")
    (target / "__init__.py.tmp").rename(done)  # last: a build cut short is redone
    return out


def preload(out: pathlib.Path | str, package: str = PACKAGE) -> None:
    """Load the built libraries into this process, so the dispatch's open by name finds them
    (``LD_LIBRARY_PATH`` is read once, when a process starts)."""
    import ctypes

    lib = pathlib.Path(out) / "lib"
    for kind in ("rosidl_generator_c", "rosidl_typesupport_c", "rosidl_typesupport_fastrtps_c",
                 "rosidl_typesupport_introspection_c", "rosidl_generator_py"):
        ctypes.CDLL(str(lib / f"lib{package}__{kind}.so"), mode=ctypes.RTLD_GLOBAL)


if __name__ == "__main__":
    args = sys.argv[1:]
    print(build(args[0] if args else "build/nav2_msgs", *args[1:2], *args[2:3]))
