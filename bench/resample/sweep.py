#!/usr/bin/env python3
"""Sweep driver: resample+order-2 baseline (./rsb enc) and sisr (sisrz/unsisrz + ./rsb cmp).
Writes raw per-clip results to results_base.tsv and results_sisr.tsv."""
import os, subprocess, struct, sys, glob, time
from concurrent.futures import ThreadPoolExecutor

TOP = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
D = os.environ.get('RSB_WORK', '/tmp/sisr-resample')  # work folder: corpus/, tmp/, results
SETS = {'cmu_daz': (120, [0, 60, 30, 20, 15, 12, 10]),
        'bandai1': (30, [0, 20, 15, 12, 10])}
EB = [0.01, 0.02, 0.035, 0.05, 0.075, 0.1, 0.15, 0.2, 0.35, 0.5, 0.75, 1, 1.5, 2, 3, 4, 6, 8]
ES = [0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1, 1.5, 2, 3, 4, 6, 8]

def clips(ds):
    return sorted(glob.glob(f'{D}/corpus/{ds}/*.bvh'))

def base_job(a):
    ds, f, rate, e, idx = a
    tmp = f'{D}/tmp/b{idx}.bin'
    out = subprocess.run([os.path.join(D, 'rsb'), 'enc', f, str(rate), str(e), str(e), tmp], capture_output=True, text=True, check=True).stdout
    return [f'{ds}\t{os.path.basename(f)}\t{rate}\t{e}\t' + '\t'.join(l.split()) for l in out.strip().split('\n')]

def block_bytes(path):
    b = open(path, 'rb').read(); p = 16; blk = 0
    while p < len(b):
        t, fl, _, _, L, crc = struct.unpack_from('<BBBBII', b, p)
        if t == 2: blk += L
        p += 12 + L + 4
    assert p == len(b)
    return blk, len(b)

def run_retry(cmd, stdout):
    for k in range(20):
        with open(stdout, 'wb') as o:
            r = subprocess.run(cmd, stdout=o, stderr=subprocess.PIPE)
        if r.returncode == 0: return
        time.sleep(3)
    raise RuntimeError(f'{cmd}: {r.stderr}')

def sisr_job(a):
    ds, f, e, idx = a
    s = f'{D}/tmp/s{idx}.sisr'; d = f'{D}/tmp/s{idx}.bvh'
    run_retry([os.path.join(TOP, 'sisrz'), '-c', '--max-error', str(e), '--max-pos-error', str(e), f], s)
    run_retry([os.path.join(TOP, 'unsisrz'), '-c', s], d)
    blk, tot = block_bytes(s)
    out = subprocess.run([os.path.join(D, 'rsb'), 'cmp', f, d], capture_output=True, text=True, check=True).stdout.split()
    os.remove(s); os.remove(d)
    out[3] = str(blk)
    return [f'{ds}\t{os.path.basename(f)}\t0\t{e}\t' + '\t'.join(['sisr'] + out[1:]) + f'\t{tot}']

if __name__ == '__main__':
    os.makedirs(f'{D}/tmp', exist_ok=True)
    what = sys.argv[1:] or ['base', 'sisr']
    if 'base' in what:
        jobs = []
        for ds, (nat, rates) in SETS.items():
            for f in clips(ds):
                for r in rates:
                    for e in EB:
                        jobs.append((ds, f, r, e, len(jobs)))
        with ThreadPoolExecutor(2) as ex, open(f'{D}/results_base.tsv', 'w') as o:
            for ls in ex.map(base_job, jobs):
                o.write('\n'.join(ls) + '\n')
    if 'sisr' in what:
        jobs = []
        for ds in SETS:
            for f in clips(ds):
                for e in ES:
                    jobs.append((ds, f, e, len(jobs)))
        with ThreadPoolExecutor(2) as ex, open(f'{D}/results_sisr.tsv', 'w') as o:
            for ls in ex.map(sisr_job, jobs):
                o.write('\n'.join(ls) + '\n')
