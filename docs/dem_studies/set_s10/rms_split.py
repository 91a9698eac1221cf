#!/usr/bin/env python3
"""The driver-against-DEM RMS of sigma1/sigma3 at 50 kPa (docs/figures/compare_*.csv, the default against
calibration/data/fits/dem_shear_0_running_mean.timeseries.csv) split at eps_1 = 2 %, with the mean bias
(model - DEM) after 2 %, the model's end ratio and the DEM's mean ratio after 2 %, for one or more commits:
    python3 docs/dem_studies/set_s10/rms_split.py 02b3bad HEAD
(same definition as compare_rms.csv: model interpolated at the DEM's eps_1, strains from the DEM's first row)"""
import bisect, csv, io, subprocess, sys


def rd(txt):
    return list(csv.DictReader(l for l in io.StringIO(txt) if not l.startswith('#')))


def rms(a):
    return (sum(v * v for v in a) / len(a)) ** .5


for rev in sys.argv[1:] or ['HEAD']:
    g = lambda f: subprocess.run(['git', 'show', f'{rev}:{f}'], capture_output=True, text=True, check=True).stdout
    dem = rd(g('calibration/data/fits/dem_shear_0_running_mean.timeseries.csv'))
    e0 = float(dem[0]['eps_1'])
    de = [float(r['eps_1']) - e0 for r in dem]
    dr = [float(r['sigma_1']) / float(r['sigma_3']) for r in dem]
    late_dem = [y for x, y in zip(de, dr) if x >= 0.02]
    print(f"{rev}: DEM (running mean) sigma1/sigma3 mean over eps1 >= 2 %: {sum(late_dem) / len(late_dem):.3f}")
    for m in ('microstructural', 'modified_cam_clay'):
        mo = rd(g(f'docs/figures/compare_{m}.csv'))
        me = [float(r['eps_1']) for r in mo]
        mr = [float(r['sigma_1']) / float(r['sigma_3']) for r in mo]

        def at(x):
            i = min(max(bisect.bisect_left(me, x), 1), len(me) - 1)
            t = (x - me[i - 1]) / (me[i] - me[i - 1]) if me[i] > me[i - 1] else 0.0
            return mr[i - 1] + t * (mr[i] - mr[i - 1])

        res = [at(x) - y for x, y in zip(de, dr)]
        early = [r for x, r in zip(de, res) if x < 0.02]
        late = [r for x, r in zip(de, res) if x >= 0.02]
        print(f"  {m}: rms {rms(res):.3f} (eps1 < 2 %: {rms(early):.3f}, >= 2 %: {rms(late):.3f}; "
              f"mean bias after 2 % {sum(late) / len(late):+.3f}); model end {mr[-1]:.3f}")
