// The dance as BVH, made on the page from the glTF it plays, as
// dance2gltf's own BVH writer makes it (src/export/bvh.rs): OFFSETs in
// centimetres from the rest pose with every joint's axes the world's, End
// Sites on the leaves, a ROOT with 6 channels and joints with `Zrotation
// Xrotation Yrotation`, one MOTION line per frame in degrees, each frame's
// angles the solution nearest the previous frame's. A page of a long song
// would double in size if it carried the BVH text; the glTF holds the same
// motion.
//
// `dance2gltfBvh(glb, leaves, fps)` takes the GLB's bytes, the leaf bones'
// lengths in metres by name (their End Sites), and the frame rate, and
// returns the text, or null when the file has no animation of its skeleton.
'use strict';
globalThis.dance2gltfBvh = (() => {
  const CM = 100;

  // Quaternions as [x, y, z, w], vectors as [x, y, z].
  const qmul = (a, b) => [
    a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
    a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
    a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
    a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
  ];
  const qinv = (q) => {
    const n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    return [-q[0] / n, -q[1] / n, -q[2] / n, q[3] / n];
  };
  const qnorm = (q) => {
    const n = Math.hypot(q[0], q[1], q[2], q[3]);
    return [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
  };
  const rotate = (q, v) => {
    const t = qmul(qmul(q, [v[0], v[1], v[2], 0]), [-q[0], -q[1], -q[2], q[3]]);
    return [t[0], t[1], t[2]];
  };
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const deg = (r) => (r * 180) / Math.PI;

  /** Z, X, Y angles in degrees with R = Rz * Rx * Ry. */
  function eulerZxy(q) {
    const [x, y, z, w] = q;
    const r01 = 2 * (x * y - w * z);
    const r11 = 1 - 2 * (x * x + z * z);
    const r21 = 2 * (y * z + w * x);
    const r20 = 2 * (x * z - w * y);
    const r22 = 1 - 2 * (x * x + y * y);
    const ax = Math.asin(Math.min(1, Math.max(-1, r21)));
    return [deg(Math.atan2(-r01, r11)), deg(ax), deg(Math.atan2(-r20, r22))];
  }

  /** Of the two solutions and their turns by 360 degrees, the nearest to `near`. */
  function nearest(a, near) {
    if (!near) return a;
    const b = [a[0] + 180, 180 - a[1], a[2] + 180];
    const wrap = (v) => v.map((x, i) => x - Math.round((x - near[i]) / 360) * 360);
    const [wa, wb] = [wrap(a), wrap(b)];
    const d2 = (v) => v.reduce((s, x, i) => s + (x - near[i]) ** 2, 0);
    return d2(wa) <= d2(wb) ? wa : wb;
  }

  /** The GLB's JSON and BIN chunks. */
  function chunks(bytes) {
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    let at = 12;
    let json = null;
    let bin = null;
    while (at + 8 <= bytes.length) {
      const length = view.getUint32(at, true);
      const type = view.getUint32(at + 4, true);
      const body = bytes.subarray(at + 8, at + 8 + length);
      if (type === 0x4e4f534a) json = JSON.parse(new TextDecoder().decode(body));
      if (type === 0x004e4942) bin = body;
      at += 8 + length;
    }
    return { json, bin };
  }

  /** An accessor's float values (tightly packed), as arrays of `width`. */
  function floats(json, bin, index) {
    const accessor = json.accessors[index];
    const view = json.bufferViews[accessor.bufferView];
    const width = { SCALAR: 1, VEC3: 3, VEC4: 4 }[accessor.type];
    if (accessor.componentType !== 5126 || !width || (view.byteStride && view.byteStride !== 4 * width)) {
      throw new Error('unsupported accessor');
    }
    const offset = bin.byteOffset + (view.byteOffset || 0) + (accessor.byteOffset || 0);
    const data = new Float32Array(bin.buffer.slice(offset, offset + 4 * width * accessor.count));
    const out = [];
    for (let i = 0; i < accessor.count; i++) out.push(Array.from(data.subarray(i * width, (i + 1) * width)));
    return out;
  }

  return function bvh(glb, leaves, fps) {
    const { json, bin } = chunks(glb);
    if (!json || !bin || !json.animations || !json.skins) return null;
    const nodes = json.nodes;
    const joints = json.skins[0].joints;
    const isJoint = new Set(joints);
    const root = json.skins[0].skeleton ?? joints[0];
    const parent = new Map();
    nodes.forEach((n, i) => (n.children || []).forEach((c) => parent.set(c, i)));
    const kids = (i) => (nodes[i].children || []).filter((c) => isJoint.has(c));
    // The joints depth first from the root, each after its parent.
    const order = [];
    const visit = (i) => {
      order.push(i);
      kids(i).forEach(visit);
    };
    visit(root);
    // Keys per joint: the root's translation and every joint's rotation.
    const anim = json.animations[0];
    const rotations = new Map();
    let translations = null;
    let frames = 0;
    for (const channel of anim.channels) {
      const sampler = anim.samplers[channel.sampler];
      const values = floats(json, bin, sampler.output);
      frames = Math.max(frames, values.length);
      if (channel.target.path === 'rotation') rotations.set(channel.target.node, values);
      if (channel.target.path === 'translation' && channel.target.node === root) translations = values;
    }
    const restLocal = (i) => nodes[i].rotation || [0, 0, 0, 1];
    const offset = (i) => nodes[i].translation || [0, 0, 0];
    // World transforms of the joints from their local rotations.
    const globals = (rootAt, local) => {
      const out = new Map();
      for (const i of order) {
        if (i === root) out.set(i, { p: rootAt, q: local(i) });
        else {
          const g = out.get(parent.get(i));
          out.set(i, { p: add(g.p, rotate(g.q, offset(i))), q: qmul(g.q, local(i)) });
        }
      }
      return out;
    };
    const rest = globals(offset(root), restLocal);
    const f6 = (v) => v.map((x) => x.toFixed(6)).join(' ');
    const lines = ['HIERARCHY'];
    const hierarchy = (i, depth) => {
      const tab = '\t'.repeat(depth);
      const at = i === root ? [0, 0, 0] : scale(sub(rest.get(i).p, rest.get(parent.get(i)).p), CM);
      lines.push(`${tab}${depth === 0 ? 'ROOT' : 'JOINT'} ${nodes[i].name}`, `${tab}{`);
      lines.push(`${tab}\tOFFSET ${f6(at)}`);
      lines.push(
        depth === 0
          ? `${tab}\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation`
          : `${tab}\tCHANNELS 3 Zrotation Xrotation Yrotation`,
      );
      if (kids(i).length === 0) {
        const end = scale(rotate(rest.get(i).q, [0, leaves[nodes[i].name] || 0, 0]), CM);
        lines.push(`${tab}\tEnd Site`, `${tab}\t{`, `${tab}\t\tOFFSET ${f6(end)}`, `${tab}\t}`);
      }
      kids(i).forEach((c) => hierarchy(c, depth + 1));
      lines.push(`${tab}}`);
    };
    hierarchy(root, 0);
    lines.push('MOTION', `Frames: ${frames}`, `Frame Time: ${(1 / fps).toFixed(10)}`);
    let previous = null;
    for (let k = 0; k < frames; k++) {
      const rootAt = translations ? translations[Math.min(k, translations.length - 1)] : offset(root);
      const keys = (i) => {
        const r = rotations.get(i);
        return r ? r[Math.min(k, r.length - 1)] : restLocal(i);
      };
      const world = globals(rootAt, keys);
      // Each joint's turn away from its rest orientation, in the world.
      const delta = new Map(order.map((i) => [i, qmul(world.get(i).q, qinv(rest.get(i).q))]));
      const angles = order.map((i, n) => {
        const local = i === root ? delta.get(i) : qmul(qinv(delta.get(parent.get(i))), delta.get(i));
        return nearest(eulerZxy(qnorm(local)), previous && previous[n]);
      });
      lines.push([f6(scale(rootAt, CM)), ...angles.map(f6)].join(' '));
      previous = angles;
    }
    return `${lines.join('\n')}\n`;
  };
})();
