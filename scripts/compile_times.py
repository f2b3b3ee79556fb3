#!/usr/bin/env python3
"""Compile time per translation unit of the `isac` program's libraries, in one build tree or two
side by side (issue 23 item 8).

    scripts/compile_times.py BUILD [BUILD_B] [--filter REGEX] [--reps N]

BUILD is a configured build folder (build/release: its compile_commands.json). Each translation
unit of support/ expr/ problems/ solvers/ design/ estimation/ app/ is compiled with the build's
own command (no ccache, object to /dev/null), one at a time. With BUILD_B (e.g. the same
commit's parent configured in another folder) each unit is compiled in both trees, alternating
which goes first, so that a shared machine's load falls on both alike: compare the ratio, not
the seconds. The last line estimates the -j2 wall time of the compiles (list scheduling, the
libraries one after another as the Makefile generator builds them; links not counted)."""
import json, os, re, shlex, subprocess, sys, time

LIBS = ['support/', 'expr/', 'problems/', 'solvers/', 'design/', 'estimation/studies/',
        'estimation/', 'app/']
CHAIN = ['support/', 'expr/', 'problems/', 'solvers/', 'design/', 'estimation/',
         'estimation/studies/', 'app/']


def commands(build):
    source = os.path.abspath(os.path.join(build, '..', '..'))
    out = {}
    for e in json.load(open(os.path.join(build, 'compile_commands.json'))):
        f = os.path.relpath(e['file'], source)
        if not f.startswith(tuple(LIBS)):
            continue
        c = shlex.split(e['command'])
        c[c.index('-o') + 1] = '/dev/null'
        out[f] = (c, e['directory'])
    return out


def seconds(cmd):
    t = time.monotonic()
    p = subprocess.run(cmd[0], cwd=cmd[1], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f'compile failed: {" ".join(cmd[0])}\n{p.stderr[:4000]}')
    return time.monotonic() - t


def wall_j2(times):
    t = 0.0
    for lib in CHAIN:
        workers = [t, t]
        for f in sorted(times):
            if next(k for k in LIBS if f.startswith(k)) == lib:
                i = workers.index(min(workers))
                workers[i] += times[f]
        t = max(workers)
    return t


def main():
    args = sys.argv[1:]
    flt = re.compile(args.pop(args.index('--filter') + 1)) if '--filter' in args else None
    if '--filter' in args:
        args.remove('--filter')
    reps = int(args.pop(args.index('--reps') + 1)) if '--reps' in args else 1
    if '--reps' in args:
        args.remove('--reps')
    if not 1 <= len(args) <= 2:
        sys.exit(__doc__)
    trees = [commands(b) for b in args]
    sums = [{} for _ in trees]
    for n, f in enumerate(sorted(trees[0])):
        if flt and not flt.search(f):
            continue
        got = [[] for _ in trees]
        for r in range(reps):
            order = list(range(len(trees)))
            if (n + r) % 2:
                order.reverse()
            for i in order:
                if f in trees[i]:
                    got[i].append(seconds(trees[i][f]))
        cells = []
        for i, g in enumerate(got):
            if g:
                sums[i][f] = sum(g) / len(g)
            cells.append(' '.join(f'{x:.1f}' for x in g) or '-')
        print(f'{f} {" | ".join(cells)} | load {os.getloadavg()[0]:.1f}', flush=True)
    for i, s in enumerate(sums):
        print(f'{args[i]}: {len(s)} units, {sum(s.values()):.0f} s in all, '
              f'-j2 estimate {wall_j2(s):.0f} s')


if __name__ == '__main__':
    main()
