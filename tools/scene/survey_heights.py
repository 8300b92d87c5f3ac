#!/usr/bin/python3
# Per true building of a rendered survey (`gapf-render dji-survey`): the mapped buildings whose
# centre lies on its footprint or within 3 m of it (nearest first; one is what the rendered-survey
# test asserts), their top, height interval, source and observations, and the parallax fit's
# views, height, sigma and RMS from `gapf --log-level debug run`'s log.
#   gapf-render dji-survey --out S --area 120 --seed 3
#   gapf --log-level debug run --input S/photos --out OUT --home LAT,LON,ALT ... > run.log 2>&1
#   /usr/bin/python3 tools/scene/survey_heights.py OUT run.log S      (OUT/photos: the sequence)
import json, sys, re, math
out, log, root = sys.argv[1], sys.argv[2], sys.argv[3]
obs = [o for o in json.load(open(out + '/photos/obstacles.json'))['obstacles'] if o['class'] == 'building']
fits = {}
for l in open(log):
    m = re.search(r'parallax fit of (\w+): (\d+) views, height ([\d.]+) m \(sigma ([\d.]+).*rms ([\d.]+) px', l)
    if m:
        share = re.search(r'outliers (\d+) %', l)
        fits[m.group(1)] = '%s views, fit %.2f m, sigma %.2f, rms %.2f px, outliers %s %%%s' % (
            m.group(2), float(m.group(3)), float(m.group(4)), float(m.group(5)), share.group(1) if share else '?', ' (refused)' if 'refused' in l else '')
    m = re.search(r'parallax fit of (\w+): (\d+) views, no solution', l)
    if m: fits[m.group(1)] = '%s views, no solution' % m.group(2)
w = json.load(open(root + '/truth/world.json'))
within = single = 0
for b in w['buildings']:
    near = []
    for o in obs:
        d = math.hypot(o['center'][0] - b['centre'][0], o['center'][1] - b['centre'][1])
        if abs(o['center'][0] - b['centre'][0]) < b['size_x'] / 2 + 3 and abs(o['center'][1] - b['centre'][1]) < b['size_y'] / 2 + 3: near.append((d, o))
    near.sort(key=lambda x: x[0])
    single += len(near) == 1
    print('%s %s %.1f m (%s), %d mapped:' % (b['id'], b['roof'], b['height'], '%.1f x %.1f' % (b['size_x'], b['size_y']), len(near)))
    for i, (d, o) in enumerate(near):
        h = o['size'][2] if o['shape'] == 'box' else float('nan')
        top = o['center'][2] + o['size'][2] / 2
        err = (top - b['height']) / b['height'] * 100
        if i == 0 and abs(err) <= 15 and d < 2: within += 1
        lo, hi = o['uncertainty']['top_bounds_z_m']
        print('   %s %.1f m (%+.0f %%; interval %.1f to %.1f m) %-13s %2d obs, %.2f m off; %s' % (
            o['id'], top, err, lo, hi, o['height_source'], o['observations'], d, fits.get(o['id'], '-')))
print('nearest within 15 %% and 2 m: %d of %d; one mapped building: %d of %d' % (within, len(w['buildings']), single, len(w['buildings'])))
