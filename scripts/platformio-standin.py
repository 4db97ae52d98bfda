#!/usr/bin/env python3
"""Runs platformio/build.py outside PlatformIO, with a stand-in for the SCons environments
it is given, and prints what the script left in them as JSON.

PlatformIO's platforms and compilers come from its own registry, so the packaging check
cannot run `pio run`. This gives the script what PlatformIO would (Import("env") and
Import("projenv"), DefaultEnvironment(), a board's build.cpu, the build's flags and the
platformio.ini options) and reports the program's link and include settings, or the exit
status the script asked for.

    platformio-standin.py LIBRARY_DIR BUILD_DIR CPU [--hard-float] [--native] [OPTION=VALUE...]
"""
import json
import os
import sys


class Exited(Exception):
    """env.Exit(status): PlatformIO stops the build there."""

    def __init__(self, status):
        super().__init__(status)
        self.status = status


class Board:
    def __init__(self, cpu):
        self.cpu = cpu

    def get(self, key, default=None):
        return self.cpu if key == "build.cpu" else default


class Environment(dict):
    """The part of a SCons construction environment that build.py uses."""

    def __init__(self, build_dir, cpu, flags, options, platform):
        super().__init__(CCFLAGS=list(flags), LINKFLAGS=list(flags), PIOPLATFORM=platform)
        self.build_dir = build_dir
        self.board = Board(cpu)
        self.options = options

    def GetProjectOption(self, name, default=None):
        return self.options.get(name, default)

    def BoardConfig(self):
        return self.board

    def Flatten(self, lists):
        return [item for sub in lists for item in sub]

    def subst(self, text):
        return text.replace("$BUILD_DIR", self.build_dir)

    def Exit(self, status):
        raise Exited(status)

    def Append(self, **values):
        for key, items in values.items():
            self.setdefault(key, []).extend(items)

    def Prepend(self, **values):
        for key, items in values.items():
            self[key] = list(items) + self.get(key, [])


def main(argv):
    library, build_dir, cpu = argv[1:4]
    rest = argv[4:]
    flags = ["-mfloat-abi=hard"] if "--hard-float" in rest else []
    platform = "native" if "--native" in rest else "ststm32"
    options = dict(arg.split("=", 1) for arg in rest if "=" in arg)
    envs = {name: Environment(build_dir, cpu, flags, options, platform)
            for name in ("env", "projenv", "global")}

    def scons_import(*names):
        for name in names:
            script_globals[name] = envs[name]

    script = os.path.join(library, "platformio", "build.py")
    script_globals = {
        "__file__": script,
        "Import": scons_import,
        "DefaultEnvironment": lambda: envs["global"],
    }
    os.chdir(library)  # PlatformIO runs the script from the library's directory
    status = 0
    try:
        with open(script) as source:
            exec(compile(source.read(), script, "exec"), script_globals)
    except Exited as stop:
        status = stop.status
    report = {
        "status": status,
        "LIBPATH": envs["global"].get("LIBPATH", []),
        "LIBS": envs["global"].get("LIBS", []),
        "LINKFLAGS": envs["global"].get("LINKFLAGS", []),
        "CPPPATH": envs["projenv"].get("CPPPATH", []),
    }
    print(json.dumps(report))


if __name__ == "__main__":
    main(sys.argv)
