#!/usr/bin/env python3
"""Aggregate results_base.tsv / results_sisr.tsv and print the tables (markdown)."""
import os, math, collections, sys

TOP = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
D = os.environ.get('RSB_WORK', '/tmp/sisr-resample')  # work folder: corpus/, tmp/, results
NATIVE = {'cmu_daz': 120, 'bandai1': 30}
F = ['frames', 'ch', 'bytes', 'nrot', 'sumrot', 'sqrot', 'maxrot', 'nmov', 'summov', 'maxmov', 'npos', 'sumpos', 'maxpos']

agg = collections.OrderedDict()
def add(key, vals, tot=None):
    a = agg.setdefault(key, dict(raw=0, bytes=0, tot=0, nrot=0, sumrot=0, sqrot=0, maxrot=0, nmov=0, summov=0, maxmov=0,
                                 npos=0, sumpos=0, maxpos=0, n=0))
    v = dict(zip(F, vals))
    a['raw'] += 4 * v['frames'] * v['ch']; a['bytes'] += v['bytes']; a['n'] += 1
    if tot is not None: a['tot'] += tot
    for k in ('nrot', 'sumrot', 'sqrot', 'nmov', 'summov', 'npos', 'sumpos'): a[k] += v[k]
    for k in ('maxrot', 'maxmov', 'maxpos'): a[k] = max(a[k], v[k])

for line in open(f'{D}/results_base.tsv'):
    ds, clip, rate, e, tag, *vals = line.split('\t')
    rate = int(rate) or NATIVE[ds]
    add((ds, 'order2' if rate == NATIVE[ds] else f'rs{rate}-{tag}', rate, tag, float(e)), [float(x) for x in vals])
for line in open(f'{D}/results_sisr.tsv'):
    ds, clip, rate, e, tag, *vals = line.split('\t')
    vals = [float(x) for x in vals]
    add((ds, 'sisr', 0, 'sisr', float(e)), vals[:-1], vals[-1])

def m(a):
    return dict(ratio=a['raw'] / a['bytes'], mean=a['sumrot'] / a['nrot'], rms=math.sqrt(a['sqrot'] / a['nrot']),
                max=a['maxrot'], mmean=a['summov'] / max(a['nmov'], 1), mmax=a['maxmov'],
                pmean=a['sumpos'] / max(a['npos'], 1), pmax=a['maxpos'],
                fileratio=a['raw'] / a['tot'] if a['tot'] else float('nan'))

# curves: (ds, codec) -> list of (metrics, e)
curves = collections.defaultdict(list)
seen = set()
for key, a in agg.items():
    ds, codec, rate, tag, e = key
    if codec == 'order2' and tag == 'natural': continue  # identical to catmull at native rate
    curves[(ds, codec)].append((m(a), e))

def interp(points, metric, target):
    """log-log interpolation of ratio at metric == target on the Pareto frontier."""
    pts = sorted((p[metric], p['ratio']) for p, e in points if p[metric] > 0)
    front = []
    for x, y in pts:
        if not front or y > front[-1][1]: front.append((x, y))
    if not front or target < front[0][0] - 1e-12: return None
    for (x0, y0), (x1, y1) in zip(front, front[1:]):
        if x0 <= target <= x1:
            t = (math.log(target) - math.log(x0)) / (math.log(x1) - math.log(x0))
            return math.exp(math.log(y0) + t * (math.log(y1) - math.log(y0)))
    if abs(target - front[-1][0]) < 1e-9 * target: return front[-1][1]
    # target beyond the largest error reached: the frontier's best ratio is a lower bound, report None
    return None

def fmt(x, d=1):
    return '-' if x is None else f'{x:.{d}f}'

out = []
P = out.append
P('## Full sweeps (aggregated as total raw / total bytes)\n')
for ds in NATIVE:
    for (d2, codec), pts in sorted(curves.items()):
        if d2 != ds: continue
        P(f'### {ds} / {codec}\n')
        P('| e | ratio | rot mean | rot rms | rot max | moving mean | moving max | pos mean | pos max |' + (' whole-file ratio |' if codec == 'sisr' else ''))
        P('|---|---|---|---|---|---|---|---|---|' + ('---|' if codec == 'sisr' else ''))
        for p, e in sorted(pts, key=lambda z: z[1]):
            P(f"| {e:g} | {p['ratio']:.1f} | {p['mean']:.4f} | {p['rms']:.4f} | {p['max']:.3f} | {p['mmean']:.4f} | {p['mmax']:.3f} | {p['pmean']:.4f} | {p['pmax']:.3f} |"
              + (f" {p['fileratio']:.1f} |" if codec == 'sisr' else ''))
        P('')

def matched(metric, targets, title):
    P(f'## Matched {title}\n')
    P('| dataset | target (deg) | sisr | best resample baseline (rate, kernel) | order-2 native rate | sisr / best baseline | sisr / order-2 | sisr / max(both) |')
    P('|---|---|---|---|---|---|---|---|')
    for ds in NATIVE:
        for t in targets:
            s = interp(curves[(ds, 'sisr')], metric, t)
            o = interp(curves[(ds, 'order2')], metric, t)
            best = None
            for (d2, codec), pts in curves.items():
                if d2 != ds or not codec.startswith('rs'): continue
                r = interp(pts, metric, t)
                if r is not None and (best is None or r > best[0]): best = (r, codec[2:])
            bb = max([x for x in (best[0] if best else None, o) if x is not None], default=None)
            lab = f'{best[0]:.1f} ({best[1]})' if best else '-'
            P(f"| {ds} | {t:g} | {fmt(s)} | {lab} | {fmt(o)} | {fmt(s / best[0] if (s and best) else None, 2)} | {fmt(s / o if (s and o) else None, 2)} | {fmt(s / bb if (s and bb) else None, 2)} |")
    P('')

matched('mean', [0.05, 0.1, 0.25, 0.5, 1.0], 'MEAN rotation error (all rotation samples)')
matched('mmean', [0.05, 0.1, 0.25, 0.5, 1.0, 2.0], 'MEAN rotation error on MOVING channels (range > 1 deg)')
matched('rms', [0.1, 0.25, 0.5, 1.0, 2.0], 'RMS rotation error (all rotation samples)')
matched('max', [0.1, 0.5, 2.0], 'MAX rotation error (all rotation samples)')

# per-rate table at matched mean error (which rate wins)
P('## Resample baseline per rate at matched mean rotation error (all samples), best kernel\n')
for ds in NATIVE:
    rates = sorted({c[2:].split('-')[0] for (d2, c) in curves if d2 == ds and c.startswith('rs')}, key=int, reverse=True)
    P(f'### {ds}\n')
    P('| target | order-2 | ' + ' | '.join(f'{r} fps cr / nat' for r in rates) + ' |')
    P('|---|---|' + '---|' * len(rates))
    for t in [0.05, 0.1, 0.25, 0.5, 1.0]:
        row = [fmt(interp(curves[(ds, 'order2')], 'mean', t))]
        for r in rates:
            a = interp(curves.get((ds, f'rs{r}-catmull'), []), 'mean', t)
            b = interp(curves.get((ds, f'rs{r}-natural'), []), 'mean', t)
            row.append(f'{fmt(a)} / {fmt(b)}')
        P(f'| {t:g} | ' + ' | '.join(row) + ' |')
    P('')

print('\n'.join(out))
