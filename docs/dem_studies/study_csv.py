"""CSV helpers shared by the DEM study scripts (docs/dem_studies/*/): the program's CSV files carry
'# key: value' comment lines before the column names.
    import sys, os; sys.path.insert(0, <docs/dem_studies>); import study_csv
(not "_csv": that name is the standard library's C module behind csv, which a local _csv.py would shadow)"""
import csv


def rows_of(path):
    """The data rows of a CSV file with '#' comment lines, as dicts of strings."""
    with open(path) as f:
        return list(csv.DictReader(l for l in f if not l.startswith('#')))


def comment(path, key):
    """The value of the leading comment '# key: value' of a CSV file ('' if absent)."""
    with open(path) as f:
        for l in f:
            if l.startswith('# ' + key + ':'):
                return l.split(':', 1)[1].strip()
            if not l.startswith('#'):
                break
    return ''


def read_with_comments(path):
    """(comments as {key: value}, data rows as dicts) of a CSV file with '#' comment lines."""
    head, lines = {}, []
    with open(path) as f:
        for l in f:
            if l.startswith('#'):
                k, _, v = l[1:].partition(':')
                head[k.strip()] = v.strip()
            else:
                lines.append(l)
    return head, list(csv.DictReader(lines))


def write_table(path, command, rows, fieldnames=None):
    """Writes rows (dicts) to path with the first line '# <command>' (how the table was made) and
    the column names of the first row (or fieldnames)."""
    with open(path, 'w') as f:
        f.write('# ' + command + '\n')
        w = csv.DictWriter(f, fieldnames=fieldnames or list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


def last_stage(rows):
    """the rows of a time series' last stage (e.g. the shear stage of a shear preset)"""
    return [x for x in rows if x['stage'] == rows[-1]['stage']]


def preparation(rows):
    """(the preparation's rows (stage 0), the largest p from the first e <= 0.35 on) of a
    time series: the preparation's overshoot past jamming (the approach starts at the scenario's
    default approach_void_ratio 0.35)."""
    prep = [x for x in rows if int(float(x['stage'])) == 0]
    started, over = False, 0.0
    for x in prep:
        started = started or float(x['e']) <= 0.35
        if started:
            over = max(over, float(x['p']))
    return prep, over
