// Follow a moving base: shift meshcat's camera and its orbit target by the base link's
// displacement since the last frame, so the robot keeps its place on the screen while the
// user can still orbit and zoom.  Shared by the HTML replay and report.html.
window.smcFollower = function (viewer) {
  "use strict";
  const THREE = MeshCat.THREE;
  let from = null;
  return {
    reset() { from = null; },
    // on: follow now; names: node names of the links on the root joint (the first drawn one).
    step(on, names) {
      if (!on || !names) { from = null; return; }
      let robot = viewer.scene_tree;
      for (const k of ["meshcat", "smc_mm", "robot"]) robot = robot && robot.children[k];
      const name = robot && names.find((n) => robot.children[n]);
      const node = name && robot.children[name];
      const cam = viewer.camera;
      if (!node || !cam.parent) return;
      const p = cam.parent.worldToLocal(node.object.getWorldPosition(new THREE.Vector3()));
      if (from !== null) {
        const d = p.clone().sub(from);
        if (d.lengthSq() > 0) {
          cam.position.add(d);
          viewer.controls.target.add(d);
          viewer.controls.update();
          viewer.set_dirty();
        }
      }
      from = p;
    },
  };
};
