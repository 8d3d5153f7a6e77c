"""The cortexflow command line: ``cortexflow --version``, ``cortexflow run``."""

import argparse
import sys


def main(argv=None):
    import cortexflow as cf

    parser = argparse.ArgumentParser(prog="cortexflow", description=__doc__)
    parser.add_argument("--version", action="store_true", help="print version and libraries")
    commands = parser.add_subparsers(dest="command")
    run = commands.add_parser("run", help="run a simulation (default: the built-in channel scene)")
    run.add_argument("--out", default="cortexflow-output", help="output folder (default: %(default)s)")
    run.add_argument("--width", type=int, default=32, help="channel width in nodes (default: %(default)s)")
    run.add_argument("--collision", choices=["trt", "bgk"], default="trt")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)

    if args.version:
        info = cf.build_info()
        print(f"cortexflow {info.pop('version')}")
        for key, value in sorted(info.items()):
            print(f"  {key}: {value}")
        return 0
    if args.command == "run":
        from cortexflow.scenes import channel

        if args.width < 2:
            parser.error(f"--width {args.width} is not allowed; allowed: an integer >= 2")
        try:
            channel.run(args.out, width=args.width, collision=args.collision,
                        progress=False if args.no_progress else None)
        except (ValueError, RuntimeError) as error:
            print(f"cortexflow run: {error}", file=sys.stderr)
            return 1
        return 0
    parser.print_help()
    return 0


if __name__ == "__main__":
    sys.exit(main())
