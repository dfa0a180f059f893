"""Generate and build nav2_msgs' planner actions from the ``.action`` files beside this script.

    python tests/ros_interfaces/build.py OUT_DIR

The ROS 2 wheels bring the rosidl generators (rosidl_adapter, rosidl_cli,
rosidl_generator_c/py, the C type supports) with their templates, headers and
libraries, but no ament/colcon build: this script does what
``rosidl_generate_interfaces`` would for a C/Python interface package. It
translates the ``.action`` files to IDL, generates the C structs, the Fast DDS
and introspection type supports, the type support dispatch and the Python
module, and compiles them with the system's C and C++ compilers into
``OUT_DIR/lib`` (the shared libraries) and ``OUT_DIR/python/nav2_msgs`` (the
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
ACTIONS = ("ComputePathToPose", "ComputePathThroughPoses")
#: Interface packages the actions use, each a wheel with headers and libraries.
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


def _generate(out: pathlib.Path, prefix: pathlib.Path) -> pathlib.Path:
    os.environ.setdefault("AMENT_PREFIX_PATH", str(prefix))
    import rosidl_cli.entry_points as entry_points
    from rosidl_adapter.action import convert_action_to_idl
    from rosidl_cli.command.generate.api import generate

    # Each generator wheel is registered twice (egg-info and dist-info): the same entry point,
    # which rosidl_cli refuses as a duplicate when strict.
    lookup = entry_points.get_entry_points
    entry_points.get_entry_points = lambda group, *, specs=None, strict=False: lookup(group, specs=specs)
    try:
        idl_dir = out / "idl"
        (idl_dir / "action").mkdir(parents=True, exist_ok=True)
        idls = []
        for name in ACTIONS:
            convert_action_to_idl(HERE / PACKAGE, PACKAGE, pathlib.Path("action") / f"{name}.action",
                                  idl_dir / "action")
            idls.append(f"{idl_dir}:action/{name}.idl")
        gen = out / "gen"
        generate(package_name=PACKAGE, interface_files=idls, include_paths=[str(prefix / "share")],
                 output_path=gen, types=["c", "py"], typesupports=["c", "fastrtps_c", "introspection_c"])
    finally:
        entry_points.get_entry_points = lookup
    return gen


def _compile(jobs: list[list[str]]) -> None:
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        for cmd, run in zip(jobs, pool.map(lambda c: subprocess.run(c, capture_output=True, text=True), jobs)):
            if run.returncode:
                raise RuntimeError(f"{' '.join(cmd[:3])} ... failed:\n{run.stderr[-3000:]}")


def build(out: pathlib.Path | str) -> pathlib.Path:
    """Generate and compile into ``out`` (done once: a finished build is reused); returns ``out``."""
    out = pathlib.Path(out).resolve()
    done = out / "python" / PACKAGE / "action" / "__init__.py"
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
    gen = out / "gen" if (out / "gen" / "py" / "action").is_dir() else _generate(out, prefix)

    # One include tree nav2_msgs/... holding the C, Fast DDS and introspection headers.
    inc = out / "include" / PACKAGE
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

    c_dir = gen / "c" / "action"
    py_dir = gen / "py"
    generator_c = f"lib{PACKAGE}__rosidl_generator_c.so"
    _compile([shared(generator_c, sorted((c_dir / "detail").glob("*.c")),
                     [*deps("rosidl_generator_c"), "-lrosidl_runtime_c", "-lrcutils"])])
    own_c = f"-l{PACKAGE}__rosidl_generator_c"
    _compile([
        shared(f"lib{PACKAGE}__rosidl_typesupport_fastrtps_c.so",
               sorted((gen / "fastrtps_c" / "action" / "detail").glob("*.cpp")),
               [own_c, *deps("rosidl_typesupport_fastrtps_c"), *deps("rosidl_generator_c"),
                "-lrosidl_typesupport_fastrtps_c", "-lrosidl_runtime_c", "-lfastcdr", "-lrmw", "-lrcutils"], cxx=True),
        shared(f"lib{PACKAGE}__rosidl_typesupport_introspection_c.so",
               sorted((gen / "introspection_c" / "action" / "detail").glob("*.c")),
               [own_c, *deps("rosidl_typesupport_introspection_c"), *deps("rosidl_generator_c"),
                "-lrosidl_runtime_c", "-lrcutils"]),
        shared(f"lib{PACKAGE}__rosidl_typesupport_c.so", sorted(c_dir.glob("*__type_support.cpp")),
               [own_c, *deps("rosidl_typesupport_c"), *deps("rosidl_generator_c"), "-lrosidl_typesupport_c",
                "-lrosidl_runtime_c", "-lrcutils"], cxx=True),
        shared(f"lib{PACKAGE}__rosidl_generator_py.so", sorted((py_dir / "action").glob("*_s.c")),
               [own_c, *deps("rosidl_generator_py"), *deps("rosidl_generator_c"), "-lrosidl_runtime_c",
                "-lrcutils"]),
    ])
    package = out / "python" / PACKAGE
    (package / "action").mkdir(parents=True, exist_ok=True)
    for f in (py_dir / "action").glob("*.py"):
        shutil.copy(f, package / "action" / f.name)
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    _compile([shared(f"../python/{PACKAGE}/{PACKAGE}_s__rosidl_typesupport_c{suffix}",
                     [py_dir / f"_{PACKAGE}_s.ep.rosidl_typesupport_c.c"],
                     [f"-l{PACKAGE}__rosidl_generator_py", f"-l{PACKAGE}__rosidl_typesupport_c", own_c,
                      *deps("rosidl_generator_py"), "-lrosidl_runtime_c", "-lrcutils"])])
    (package / "__init__.py").write_text("")
    shutil.move(str(package / "action" / "__init__.py"), str(done.with_suffix(".tmp")))
    done.with_suffix(".tmp").rename(done)  # last: a build cut short is redone
    return out


def preload(out: pathlib.Path | str) -> None:
    """Load the built libraries into this process, so the dispatch's open by name finds them
    (``LD_LIBRARY_PATH`` is read once, when a process starts)."""
    import ctypes

    lib = pathlib.Path(out) / "lib"
    for kind in ("rosidl_generator_c", "rosidl_typesupport_c", "rosidl_typesupport_fastrtps_c",
                 "rosidl_typesupport_introspection_c", "rosidl_generator_py"):
        ctypes.CDLL(str(lib / f"lib{PACKAGE}__{kind}.so"), mode=ctypes.RTLD_GLOBAL)


if __name__ == "__main__":
    print(build(sys.argv[1] if len(sys.argv) > 1 else "build/nav2_msgs"))
