#!/usr/bin/python3
# Per true building of a rendered survey (`gapf-render dji-survey`): the detector's boxes that its
# mapped building's parallax fit used against the renderer's exact boxes of that building in the
# same photo (truth/boxes.jsonl), edge by edge, from `gapf --log-level debug run`'s log. Positive:
# the detector's box reaches further out. Roof edges are those on the far side from the image centre
# (straight down, the roof's outline), foot edges the near side (the base of the wall facing the
# camera); means over the edges the fit used and within 15 px of the exact box.
#   gapf-render dji-survey --out S --area 120 --seed 3
#   gapf --log-level debug run --input S/photos --out OUT --home LAT,LON,ALT ... > run.log 2>&1
#   /usr/bin/python3 tools/scene/survey_edges.py OUT run.log S [-v]     (-v: every view)
import json, sys, re, math, collections
out, log, root = sys.argv[1], sys.argv[2], sys.argv[3]
verbose = '-v' in sys.argv[4:]
truth = [json.loads(l) for l in open(root + '/truth/boxes.jsonl')]
survey = json.load(open(root + '/truth/survey.json'))
W, H = survey['camera']['width'], survey['camera']['height']
world = json.load(open(root + '/truth/world.json'))
obs = {o['id']: o for o in json.load(open(out + '/photos/obstacles.json'))['obstacles']}
fits = collections.defaultdict(list)
cur = None
for l in open(log):
    m = re.search(r'parallax fit of (\w+): (\d+) views, height', l)
    if m:
        cur = m.group(1)
        continue
    m = re.search(r'frame (\d+): box \(([-\d]+), ([-\d]+), ([-\d]+), ([-\d]+)\), predicted - box:(.*)', l)
    if m and cur:
        fits[cur].append((int(m.group(1)), [float(m.group(k)) for k in range(2, 6)], m.group(6).split()))
    else:
        cur = None
for b in world['buildings']:
    near = [(math.hypot(o['center'][0] - b['centre'][0], o['center'][1] - b['centre'][1]), oid) for oid, o in obs.items() if oid in fits]
    if not near or min(near)[0] > 5:
        print('%s: no fitted building within 5 m' % b['id'])
        continue
    oid = min(near)[1]
    top = obs[oid]['center'][2] + obs[oid]['size'][2] / 2
    edges = {'roof': [], 'foot': []}
    rows = []
    for f, box, res in fits[oid]:
        exact = [x['box'] for x in truth[f]['boxes'] if x['id'] == b['id']]
        if not exact:
            rows.append('  frame %d: no exact box (not in view, or dropped by the renderer)' % f)
            continue
        tb = exact[0]
        line = '  frame %-2d' % f
        for e in range(4):
            d = (box[e] - tb[e]) * (-1 if e < 2 else 1)
            lo, hi = tb[e % 2], tb[e % 2 + 2]
            centre = (W if e % 2 == 0 else H) / 2
            spans = lo <= centre <= hi
            kind = 'roof' if spans or ((e >= 2) == ((lo + hi) / 2 > centre)) else 'foot'
            used = res[e] != '-'
            if used and abs(d) < 15:
                edges[kind].append(d)
            line += ' %s %+5.1f%s' % (kind, d, '' if used else ' (left out)')
        rows.append(line)
    mean = lambda v: (sum(v) / len(v) if v else float('nan'), len(v))
    print('%s %s %.1f m: %s %.1f m (%+.0f %%); detector - exact, outward: roof edges %+.2f px (%d), foot edges %+.2f px (%d)' %
          ((b['id'], b['roof'], b['height'], oid, top, 100 * (top / b['height'] - 1)) + mean(edges['roof']) + mean(edges['foot'])))
    if verbose:
        print('\n'.join(rows))
