// Forward kinematics from the D-H table, as the library does it (include/dhik/robot.hpp):
//   standard: RotZ(theta) TransZ(d) TransX(a) RotX(alpha)
//   modified: RotX(alpha) TransX(a) RotZ(theta) TransZ(d)
// The revolute variable adds to theta, the prismatic one to d. SI units throughout (m, rad).
// A transform is a row-major 4 x 4 matrix as an array of 16 numbers.

export const identity = () => [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];

export function multiply(a, b) {
  const m = new Array(16).fill(0);
  for (let r = 0; r < 4; ++r)
    for (let c = 0; c < 4; ++c) {
      let s = 0;
      for (let k = 0; k < 4; ++k) s += a[4 * r + k] * b[4 * k + c];
      m[4 * r + c] = s;
    }
  return m;
}

/// One D-H row's transform, frame i-1 -> frame i, at joint value q (rad or m).
export function dhTransform(convention, joint, q) {
  const revolute = joint.type === 'revolute';
  const theta = joint.theta + (revolute ? q : 0);
  const d = joint.d + (revolute ? 0 : q);
  const ct = Math.cos(theta), st = Math.sin(theta);
  const ca = Math.cos(joint.alpha), sa = Math.sin(joint.alpha);
  const a = joint.a;
  if (convention === 'modified')
    return [ct, -st, 0, a, st * ca, ct * ca, -sa, -d * sa, st * sa, ct * sa, ca, d * ca, 0, 0, 0, 1];
  return [ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st, 0, sa, ca, d, 0, 0, 0, 1];
}

export const origin = (m) => [m[3], m[7], m[11]];
export const column = (m, c) => [m[c], m[4 + c], m[8 + c]];
const add = (p, v, s) => [p[0] + s * v[0], p[1] + s * v[1], p[2] + s * v[2]];

/// Every frame of the chain at q (SI): frames[0] is the base frame (after the base transform),
/// frames[i] frame i, frames[n] the flange; tool = frames[n] * tool. joints[i] gives joint i+1's
/// axis (a point and a unit direction) and the corner where its link turns from d to a (standard)
/// or from a to d (modified), so that a link can be drawn as the two segments of its row.
export function forwardKinematics(robot, q) {
  const frames = [robot.base];
  const joints = [];
  const modified = robot.convention === 'modified';
  robot.joints.forEach((joint, i) => {
    const prev = frames[i];
    const next = multiply(prev, dhTransform(robot.convention, joint, q[i]));
    if (modified) {
      const corner = add(origin(prev), column(prev, 0), joint.a);
      joints.push({ point: corner, axis: column(next, 2), corner });
    } else {
      const corner = add(origin(prev), column(prev, 2), joint.d + (joint.type === 'revolute' ? 0 : q[i]));
      joints.push({ point: origin(prev), axis: column(prev, 2), corner });
    }
    frames.push(next);
  });
  return { frames, joints, tool: multiply(frames[frames.length - 1], robot.tool) };
}

/// Z-Y-X Euler angles (A, B, C) of a transform's rotation, R = RotZ(A) RotY(B) RotX(C), as the
/// library's abc_from_rotation: B in [-pi/2, pi/2]; at gimbal lock C = 0.
export function abcFromMatrix(m) {
  const cb = Math.hypot(m[0], m[4]);
  const b = Math.atan2(-m[8], cb);
  if (cb < 1e-12) return [Math.atan2(-m[1], m[5]), b, 0];
  return [Math.atan2(m[4], m[0]), b, Math.atan2(m[9], m[10])];
}

/// Scale factors from the robot's units to SI.
export function unitFactors(units) {
  return { length: units.length === 'mm' ? 1e-3 : 1, angle: units.angle === 'deg' ? Math.PI / 180 : 1 };
}

/// A transform with its translation divided by `length` (SI -> the robot's length unit).
export const inLengthUnit = (m, length) => m.map((v, k) => (k % 4 === 3 && k < 12 ? v / length : v));
