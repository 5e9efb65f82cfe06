#!/usr/bin/python3
"""Writes office.log.gz, the small Carmen log of the streaming examples: a robot driven once
round a 24 m x 14 m office floor (corridor, offices, boxes) at 10 Hz and 1 m/s, 180-reading
FLASER scans ray-cast with 1 cm range noise, and wheel odometry with 2 % errors in the FLASER
odometry fields. Deterministic (seed 7); numpy and the standard library only.

  /usr/bin/python3 examples/cpp/data/make_office_log.py examples/cpp/data/office.log.gz
"""
import gzip, math, sys
import numpy as np

def walls():
    w = [((0, 0), (24, 0)), ((24, 0), (24, 14)), ((24, 14), (0, 14)), ((0, 14), (0, 0))]
    for x in range(0, 24, 4):
        w += [((x, 9), (x + 1.5, 9)), ((x, 5), (x + 1.5, 5))]
        if x > 0:
            w += [((x, 9), (x, 14)), ((x, 0), (x, 5))]
    for (cx, cy), (sx, sy), a in (((6, 11.5), (0.8, 0.6), 0.3), ((14, 2.5), (1.0, 0.5), -0.4),
                                  ((21, 11), (0.6, 0.6), 0.8)):
        c, s = math.cos(a), math.sin(a)
        pts = [(cx + c * dx - s * dy, cy + s * dx + c * dy)
               for dx, dy in ((-sx / 2, -sy / 2), (sx / 2, -sy / 2), (sx / 2, sy / 2), (-sx / 2, sy / 2))]
        w += [(pts[k], pts[(k + 1) % 4]) for k in range(4)]
    return np.array(w, dtype=float)  # (n, 2, 2)

def ranges(W, x, y, th, rng):
    ang = th - math.pi / 2 + np.arange(180) * math.pi / 180
    d = np.stack([np.cos(ang), np.sin(ang)], 1)  # (180, 2)
    a, b = W[:, 0], W[:, 1]
    e = b - a
    # Solve p + t d = a + u e for each beam and wall.
    den = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]
    ax, ay = a[None, :, 0] - x, a[None, :, 1] - y
    with np.errstate(divide='ignore', invalid='ignore'):
        t = (ax * e[None, :, 1] - ay * e[None, :, 0]) / den
        u = (ax * d[:, None, 1] - ay * d[:, None, 0]) / den
    t = np.where((np.abs(den) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1), t, np.inf)
    r = t.min(1)
    r = np.where(r <= 30.0, r + rng.normal(0, 0.01, r.shape), 81.83)
    return r

def drive():
    way = [(3, 7), (10, 7), (10.75, 11.5), (10.75, 7), (18, 7), (18.75, 2.5), (18.75, 7),
           (22, 7), (22, 7.5), (3, 7.5), (3, 7)]
    poses, heading = [(3.0, 7.0, math.pi)], math.pi
    for (ax, ay), (bx, by) in zip(way, way[1:]):
        turn = math.remainder(math.atan2(by - ay, bx - ax) - heading, 2 * math.pi)
        n = max(1, math.ceil(abs(turn) / math.radians(5)))
        for k in range(n):
            heading += turn / n
            poses.append((ax, ay, heading))
        L = math.hypot(bx - ax, by - ay)
        n = max(1, math.ceil(L / 0.1))
        for k in range(1, n + 1):
            poses.append((ax + (bx - ax) * k / n, ay + (by - ay) * k / n, heading))
    return poses

def main(path):
    rng = np.random.default_rng(7)
    W, truth = walls(), drive()
    odom = [truth[0]]
    for (x0, y0, t0), (x1, y1, t1) in zip(truth, truth[1:]):
        c, s = math.cos(t0), math.sin(t0)
        dx, dy = c * (x1 - x0) + s * (y1 - y0), -s * (x1 - x0) + c * (y1 - y0)
        dt = math.remainder(t1 - t0, 2 * math.pi)
        d = math.hypot(dx, dy)
        dx += rng.normal(0, 0.002 + 0.02 * d)
        dy += rng.normal(0, 0.002 + 0.02 * d)
        dt += rng.normal(0, 0.002 + 0.02 * abs(dt)) + 0.002 * d
        ox, oy, ot = odom[-1]
        c, s = math.cos(ot), math.sin(ot)
        odom.append((ox + c * dx - s * dy, oy + s * dx + c * dy, ot + dt))
    with gzip.open(path, 'wt', compresslevel=9) as f:
        f.write('# office.log.gz: written by make_office_log.py (synthetic, seed 7)\n')
        f.write('PARAM robot_frontlaser_offset 0.0 nohost 0\n')
        for k, ((x, y, t), (ox, oy, ot)) in enumerate(zip(truth, odom)):
            r = ranges(W, x, y, t, rng)
            stamp = 1000.0 + 0.1 * k
            f.write('FLASER 180 ' + ' '.join('%.2f' % v for v in r) +
                    ' %.4f %.4f %.5f %.4f %.4f %.5f %.6f host %.6f\n'
                    % (x, y, t, ox, oy, ot, stamp, stamp))
    print('%s: %d scans' % (path, len(truth)))

if __name__ == '__main__':
    main(sys.argv[1] if len(sys.argv) > 1 else 'office.log.gz')
