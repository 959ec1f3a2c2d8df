// A cylinder-person figure drawn as a person would, stroke by stroke: an
// ellipse head with an eye line and a centre line, a two-piece torso, limbs
// as tapered cylinders (two side lines each) with circles at the joints.
// Its left arm (on the right of the image) is raised above the head, the
// other hangs down. Coordinates are figure units (about 1 unit = 1 px for a
// figure 560 px tall), y down; figureStrokes() maps them onto a box.

const TAU = 2 * Math.PI;

function line(a, b, step = 5) {
  const n = Math.max(2, Math.ceil(Math.hypot(b[0] - a[0], b[1] - a[1]) / step));
  const points = [];
  for (let i = 0; i <= n; i++) points.push([a[0] + ((b[0] - a[0]) * i) / n, a[1] + ((b[1] - a[1]) * i) / n]);
  return points;
}

function ellipse(c, rx, ry, angle = 0, from = 0, to = TAU, step = 5) {
  const n = Math.max(8, Math.ceil((Math.abs(to - from) * Math.max(rx, ry)) / step));
  const cos = Math.cos(angle);
  const sin = Math.sin(angle);
  const points = [];
  for (let i = 0; i <= n; i++) {
    const t = from + ((to - from) * i) / n;
    const x = rx * Math.cos(t);
    const y = ry * Math.sin(t);
    points.push([c[0] + cos * x - sin * y, c[1] + sin * x + cos * y]);
  }
  return points;
}

// The two side lines of a tapered cylinder from a (radius ra) to b (radius rb).
function cylinder(a, b, ra, rb) {
  const dx = b[0] - a[0];
  const dy = b[1] - a[1];
  const len = Math.hypot(dx, dy);
  const nx = -dy / len;
  const ny = dx / len;
  return [
    line([a[0] + nx * ra, a[1] + ny * ra], [b[0] + nx * rb, b[1] + ny * rb]),
    line([a[0] - nx * ra, a[1] - ny * ra], [b[0] - nx * rb, b[1] - ny * rb]),
  ];
}

const J = {
  head: [300, 92],
  neck: [300, 150],
  chest: [300, 200],
  waist: [300, 262],
  pelvis: [300, 310],
  l_shoulder: [352, 172],
  l_elbow: [398, 100],
  l_wrist: [420, 28],
  r_shoulder: [248, 172],
  r_elbow: [232, 252],
  r_wrist: [226, 330],
  l_hip: [326, 322],
  l_knee: [334, 438],
  l_ankle: [338, 552],
  r_hip: [274, 322],
  r_knee: [266, 438],
  r_ankle: [262, 552],
};

/** The figure's strokes in figure units (y down), in drawing order. */
export function figureStrokesRaw() {
  const s = [];
  // head: the ellipse, the centre line and the eye line
  s.push(ellipse(J.head, 30, 40));
  s.push(line([300, 54], [300, 132], 4));
  s.push(ellipse([300, 90], 29, 6, 0, 0, Math.PI, 4));
  // neck
  s.push(...cylinder(J.neck, [300, 166], 11, 12));
  // upper torso (chest) and lower torso (hips), each an outline
  s.push([
    ...line([246, 168], [270, 258]),
    ...line([270, 258], [330, 258]),
    ...line([330, 258], [354, 168]),
    ...line([354, 168], [246, 168]),
  ]);
  s.push([
    ...line([272, 266], [262, 334]),
    ...line([262, 334], [338, 334]),
    ...line([338, 334], [328, 266]),
    ...line([328, 266], [272, 266]),
  ]);
  // arms: upper arm, elbow circle, forearm, wrist circle, hand
  for (const [sh, el, wr] of [
    [J.l_shoulder, J.l_elbow, J.l_wrist],
    [J.r_shoulder, J.r_elbow, J.r_wrist],
  ]) {
    s.push(ellipse(sh, 14, 14));
    s.push(...cylinder(sh, el, 13, 10));
    s.push(ellipse(el, 10, 10));
    s.push(...cylinder(el, wr, 10, 7));
    const dir = [wr[0] - el[0], wr[1] - el[1]];
    const len = Math.hypot(...dir);
    const hand = [wr[0] + (dir[0] / len) * 14, wr[1] + (dir[1] / len) * 14];
    s.push(ellipse(hand, 8, 13, Math.atan2(dir[1], dir[0]) + Math.PI / 2));
  }
  // legs: hip circle, thigh, knee circle, shin, ankle, foot (toes outward-forward)
  for (const [hip, knee, ankle, side] of [
    [J.l_hip, J.l_knee, J.l_ankle, 1],
    [J.r_hip, J.r_knee, J.r_ankle, -1],
  ]) {
    s.push(ellipse(hip, 18, 18));
    s.push(...cylinder(hip, knee, 18, 13));
    s.push(ellipse(knee, 13, 13));
    s.push(...cylinder(knee, ankle, 13, 8));
    s.push(ellipse([ankle[0] + side * 10, ankle[1] + 12], 16, 8));
  }
  return s;
}

/** The strokes mapped into a box (x, y, width, height), keeping the aspect. */
export function figureStrokes(box) {
  const raw = figureStrokesRaw();
  const minX = 180;
  const minY = 10;
  const w = 260;
  const h = 570;
  const scale = Math.min(box.width / w, box.height / h);
  const ox = box.x + (box.width - w * scale) / 2;
  const oy = box.y + (box.height - h * scale) / 2;
  return raw.map((stroke) => stroke.map(([x, y]) => [ox + (x - minX) * scale, oy + (y - minY) * scale]));
}
