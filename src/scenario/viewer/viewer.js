// armplan's run viewer: builds the 3-D scene and the power/energy plot from the run's data (the
// JSON in #armplan-data, written by arm_plan) with three.js, and animates the executed motion.
// The page draws what the run computed: link frames from armplan's forward kinematics at rows
// of trajectory.csv, the world versions as the events made them, summary.json verbatim.
// #status reports data-state="rendered" (with the time to the first frame) or "error".
(function () {
  'use strict';
  var status = document.getElementById('status');

  function fail(message) {
    status.dataset.state = 'error';
    status.dataset.message = String(message);
    var box = document.getElementById('error');
    box.style.display = 'block';
    box.textContent = 'viewer error: ' + message;
  }
  window.addEventListener('error', function (e) {
    fail(e.message || e);
  });

  var PALETTE = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd',
                 '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'];
  var COLOURS = {
    arm: 0xef6c00, obstacle: 0x7d93b2, hazard: 0xef9a9a, forbidden: 0xc62828,
    estimate: 0x37474f, plan: 0xd32f2f, executed: 0x2e7d32, nodes: 0x5c6bc0,
    start: 0x1565c0, goal: 0xffb300
  };

  // Round axis ticks: multiples of 1, 2 or 5 × 10^k, about `target` of them over [lo, hi].
  function niceTicks(lo, hi, target) {
    if (!(hi > lo)) { hi = lo + 1; }
    var raw = (hi - lo) / target, p = Math.pow(10, Math.floor(Math.log10(raw)));
    var step = [1, 2, 5, 10].map(function (m) { return m * p; })
      .filter(function (s) { return s >= raw; })[0];
    var ticks = [];
    for (var k = Math.ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; ++k) {
      ticks.push(Math.abs(k * step) < 1e-12 * step ? 0 : k * step);
    }
    return { ticks: ticks, step: step };
  }
  function tickText(v, step) {
    var d = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return v.toFixed(Math.min(d, 6));
  }

  function poseOf(obj, a, i) {
    obj.position.set(a[i], a[i + 1], a[i + 2]);
    obj.quaternion.set(a[i + 3], a[i + 4], a[i + 5], a[i + 6]);
  }

  // Geometries of a shape in its own frame (coarse: spheres with fewer facets, for outlines).
  function geometries(s, coarse) {
    var lon = coarse ? 12 : 32, lat = coarse ? 6 : 16;
    switch (s.kind) {
      case 'box':
        return [new THREE.BoxBufferGeometry(s.size[0], s.size[1], s.size[2])];
      case 'sphere':
        return [new THREE.SphereBufferGeometry(s.radius, lon, lat)];
      case 'cylinder':
        return [new THREE.CylinderBufferGeometry(s.radius, s.radius, s.length, 40).rotateX(Math.PI / 2)];
      case 'capsule':
        return [new THREE.CylinderBufferGeometry(s.radius, s.radius, s.length, 32, 1, true)
          .rotateX(Math.PI / 2),
        new THREE.SphereBufferGeometry(s.radius, lon, lat).translate(0, 0, s.length / 2),
        new THREE.SphereBufferGeometry(s.radius, lon, lat).translate(0, 0, -s.length / 2)];
      case 'prism': {
        var pts = [];
        for (var k = 0; k < s.polygon.length; k += 2) {
          pts.push(new THREE.Vector2(s.polygon[k], s.polygon[k + 1]));
        }
        return [new THREE.ExtrudeBufferGeometry(new THREE.Shape(pts),
          { depth: s.height, bevelEnabled: false }).translate(0, 0, -s.height / 2)];
      }
      case 'occupancy': {
        // One geometry of all the cubes (two triangles per face, flat normals).
        var h = s.voxel_size / 2, count = s.voxels.length / 3;
        var pos = new Float32Array(count * 108), nrm = new Float32Array(count * 108), w = 0;
        var quad = [[-1, -1], [1, -1], [1, 1], [-1, -1], [1, 1], [-1, 1]];
        for (var v = 0; v < count; ++v) {
          for (var a = 0; a < 3; ++a) {
            for (var sign = -1; sign <= 1; sign += 2) {
              var b = (a + 1) % 3, c = (a + 2) % 3;
              for (var q = 0; q < 6; ++q) {
                // Counter-clockwise seen from outside: swap u and v on the negative face.
                var u = sign > 0 ? quad[q][0] : quad[q][1], t = sign > 0 ? quad[q][1] : quad[q][0];
                var p = [0, 0, 0];
                p[a] = sign * h;
                p[b] = u * h;
                p[c] = t * h;
                for (var i = 0; i < 3; ++i) {
                  pos[w + i] = s.voxels[3 * v + i] + p[i];
                  nrm[w + i] = i === a ? sign : 0;
                }
                w += 3;
              }
            }
          }
        }
        var vg = new THREE.BufferGeometry();
        vg.setAttribute('position', new THREE.BufferAttribute(pos, 3));
        vg.setAttribute('normal', new THREE.BufferAttribute(nrm, 3));
        return count > 0 ? [vg] : [];
      }
      case 'mesh': {
        var g = new THREE.BufferGeometry();
        g.setAttribute('position', new THREE.Float32BufferAttribute(s.vertices, 3));
        g.setIndex(s.triangles);
        g = g.toNonIndexed();
        g.computeVertexNormals();
        return [g];
      }
    }
    throw new Error('unknown shape kind ' + s.kind);
  }

  // A shape posed in its parent: meshes with `material`, or dashed outlines (its creases, or
  // for smooth pieces such as spheres their facets' edges).
  function shapeObject(s, material, dashed) {
    var group = new THREE.Group();
    poseOf(group, s.pose, 0);
    geometries(s, !!dashed).forEach(function (g) {
      if (dashed) {
        var edges = new THREE.EdgesGeometry(g, 25);
        if (edges.attributes.position.count === 0) { edges = new THREE.EdgesGeometry(g, 1); }
        // An empty geometry would give the scene an unbounded box.
        if (edges.attributes.position.count > 0) {
          var lines = new THREE.LineSegments(edges, dashed);
          lines.computeLineDistances();
          group.add(lines);
        }
      }
      if (material) { group.add(new THREE.Mesh(g, material)); }
    });
    return group;
  }

  function line(points, colour) {
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(points, 3));
    return new THREE.Line(g, new THREE.LineBasicMaterial({ color: colour }));
  }

  function main() {
    var D = JSON.parse(document.getElementById('armplan-data').textContent);
    var S = D.summary, n = D.dof, F = D.frames, frames = F.t.length;
    var up = new THREE.Vector3(D.up[0], D.up[1], D.up[2]).normalize();
    THREE.Object3D.DefaultUp.copy(up);
    document.getElementById('title').innerHTML = '';
    document.getElementById('title').appendChild(document.createTextNode(D.name + ' '));
    var small = document.createElement('small');
    small.textContent = (D.description ? D.description + ' · ' : '') + D.robot + ', ' + n + ' DoF';
    document.getElementById('title').appendChild(small);
    var parts = [];
    if (S.status !== 'reached goal') { parts.push('NO PATH to the goal'); }
    if (D.has_energy) {
      parts.push('energy ' + S.energy.toFixed(1) + ' J');
      if (typeof S.rest_to_rest_energy === 'number' && S.trajectory_mode === 'smooth') {
        parts.push('rest-to-rest ' + S.rest_to_rest_energy.toFixed(1) + ' J (saves ' +
                   S.trajectory_saving_percent.toFixed(1) + ' %)');
      }
      if (typeof S.energy_saving_percent === 'number') {
        parts.push('energy-optimal vs shortest path: ' + S.energy_saving_percent.toFixed(1) + ' % less');
      }
    }
    parts.push('motion ' + S.motion_time.toFixed(2) + ' s');
    parts.push(D.replans.length + (D.replans.length === 1 ? ' replan' : ' replans'));
    parts.push(S.trajectory_mode + ' trajectory, planner ' + S.planner + ', ' + S.nodes + ' nodes');
    document.getElementById('summary').textContent = parts.join(' · ');

    // Renderer, scene, lights.
    var host = document.getElementById('view');
    var renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setClearColor(0xf4f6f8);
    host.appendChild(renderer.domElement);
    var scene = new THREE.Scene();
    var hemi = new THREE.HemisphereLight(0xffffff, 0x8a8a8a, 0.75);
    hemi.position.copy(up);
    scene.add(hemi);
    var sun = new THREE.DirectionalLight(0xffffff, 0.55);
    scene.add(sun);

    var mats = {
      arm: new THREE.MeshLambertMaterial({ color: COLOURS.arm }),
      obstacle: new THREE.MeshLambertMaterial({ color: COLOURS.obstacle }),
      hazard: new THREE.MeshLambertMaterial({ color: COLOURS.hazard, transparent: true, opacity: 0.35,
                                              depthWrite: false }),
      forbidden: new THREE.MeshLambertMaterial({ color: COLOURS.forbidden, transparent: true,
                                                 opacity: 0.35, depthWrite: false }),
      dashed: new THREE.LineDashedMaterial({ color: COLOURS.estimate, dashSize: 0.02, gapSize: 0.015 })
    };

    // The arm: link i between frames i and i + 1 (capsules) or rigid in frame i + 1 (shapes).
    var links = D.links.map(function (L) {
      var g = new THREE.Group();
      if (L.capsule !== undefined) {
        g.userData.capsule = true;
        g.userData.body = new THREE.Mesh(new THREE.CylinderBufferGeometry(L.capsule, L.capsule, 1, 28, 1, true),
                                         mats.arm);
        g.userData.a = new THREE.Mesh(new THREE.SphereBufferGeometry(L.capsule, 24, 12), mats.arm);
        g.userData.b = new THREE.Mesh(new THREE.SphereBufferGeometry(L.capsule, 24, 12), mats.arm);
        g.add(g.userData.body, g.userData.a, g.userData.b);
      } else {
        L.shapes.forEach(function (s) { g.add(shapeObject(s, mats.arm)); });
      }
      scene.add(g);
      return g;
    });
    var Y = new THREE.Vector3(0, 1, 0), pa = new THREE.Vector3(), pb = new THREE.Vector3(),
      dir = new THREE.Vector3();
    function placeArm(k) {
      var base = k * (n + 1) * 7;
      for (var i = 0; i < n; ++i) {
        var g = links[i], o = base + (i + 1) * 7;
        if (g.userData.capsule) {
          pa.set(F.pose[o - 7], F.pose[o - 6], F.pose[o - 5]);
          pb.set(F.pose[o], F.pose[o + 1], F.pose[o + 2]);
          dir.subVectors(pb, pa);
          var len = dir.length();
          g.userData.body.visible = len > 1e-9;
          if (len > 1e-9) {
            g.userData.body.position.addVectors(pa, pb).multiplyScalar(0.5);
            g.userData.body.quaternion.setFromUnitVectors(Y, dir.divideScalar(len));
            g.userData.body.scale.set(1, len, 1);
          }
          g.userData.a.position.copy(pa);
          g.userData.b.position.copy(pb);
        } else {
          poseOf(g, F.pose, o);
        }
      }
    }

    // The world: every shape of every version once, shown while its version is in force.
    var objects = D.geometry.map(function (e) {
      var o = e.role === 'estimate' ? shapeObject(e.shape, null, mats.dashed)
        : shapeObject(e.shape, mats[e.role === 'base' ? 'arm' : e.role]);
      o.visible = e.role === 'estimate' || e.role === 'base';
      o.userData.role = e.role;
      scene.add(o);
      return o;
    });
    var version = -1;
    function showWorld(t) {
      var v = 0;
      while (v + 1 < D.worlds.length && D.worlds[v + 1].t <= t + 1e-9) { ++v; }
      if (v === version) { return; }
      version = v;
      objects.forEach(function (o) {
        if (o.userData.role !== 'estimate' && o.userData.role !== 'base') { o.visible = false; }
      });
      D.worlds[v].shapes.forEach(function (i) { objects[i].visible = true; });
      var events = [];
      for (var k = 1; k <= v; ++k) { events.push(D.worlds[k].event); }
      document.getElementById('world').textContent = v === 0 ? 'world: initial estimate'
        : 'world after: ' + events.join(', ');
    }

    // Paths and roadmap nodes.
    var paths = new THREE.Group();
    paths.add(line(D.plan_tip, COLOURS.plan));
    paths.add(line(F.tip, COLOURS.executed));
    scene.add(paths);
    var ng = new THREE.BufferGeometry();
    ng.setAttribute('position', new THREE.Float32BufferAttribute(D.nodes, 3));
    var nodes = new THREE.Points(ng, new THREE.PointsMaterial({ color: COLOURS.nodes, size: 3,
                                                                 sizeAttenuation: false }));
    scene.add(nodes);

    // Extent of everything, for the camera, the markers and the floor grid.
    placeArm(0);
    showWorld(0);
    var box = new THREE.Box3().setFromObject(scene);
    for (var k = 0; k < frames; k += Math.max(1, Math.floor(frames / 50))) {
      for (var f = 0; f <= n; ++f) {
        var o = (k * (n + 1) + f) * 7;
        box.expandByPoint(pa.set(F.pose[o], F.pose[o + 1], F.pose[o + 2]));
      }
    }
    var centre = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3());
    var radius = Math.max(0.2, 0.5 * size.length());
    var marker = radius * 0.018;
    [['start_tip', COLOURS.start], ['goal_tip', COLOURS.goal]].forEach(function (m) {
      var s = new THREE.Mesh(new THREE.SphereBufferGeometry(marker, 20, 10),
                             new THREE.MeshLambertMaterial({ color: m[1] }));
      s.position.set(D[m[0]][0], D[m[0]][1], D[m[0]][2]);
      paths.add(s);
    });
    mats.dashed.dashSize = radius * 0.02;
    mats.dashed.gapSize = radius * 0.014;
    // A floor grid through the lowest point, across the up axis.
    var low = Infinity;
    for (var c = 0; c < 8; ++c) {
      var corner = new THREE.Vector3(c & 1 ? box.max.x : box.min.x, c & 2 ? box.max.y : box.min.y,
                                     c & 4 ? box.max.z : box.min.z);
      low = Math.min(low, corner.dot(up));
    }
    var gridSize = Math.pow(10, Math.ceil(Math.log10(2 * radius)));
    if (gridSize / 2 >= 2 * radius) { gridSize /= 2; }
    var grid = new THREE.GridHelper(gridSize, 20, 0xb0bec5, 0xdde3e8);
    grid.quaternion.setFromUnitVectors(Y, up);
    grid.position.copy(centre).addScaledVector(up, low - centre.dot(up) - 1e-3);
    scene.add(grid);

    // Camera: from the side the motion spreads least across, raised a little.
    var e1 = Math.abs(up.x) < 0.9 ? new THREE.Vector3(1, 0, 0) : new THREE.Vector3(0, 1, 0);
    e1.addScaledVector(up, -e1.dot(up)).normalize();
    var e2 = new THREE.Vector3().crossVectors(up, e1);
    var s1 = Math.abs(size.dot(e1)), s2 = Math.abs(size.dot(e2));
    var view = (s1 < s2 ? e1.clone() : e2.clone()).multiplyScalar(1.0)
      .addScaledVector(s1 < s2 ? e2 : e1, s1 < s2 ? -0.55 : 0.55).addScaledVector(up, 0.55).normalize();
    var camera = new THREE.PerspectiveCamera(40, 1, radius * 0.01, radius * 50);
    camera.position.copy(centre).addScaledVector(view, radius / Math.sin(20 * Math.PI / 180) * 0.72);
    camera.up.copy(up);
    sun.position.copy(view).addScaledVector(up, 1.5).multiplyScalar(radius * 4).add(centre);
    var controls = new THREE.OrbitControls(camera, renderer.domElement);
    controls.target.copy(centre);
    controls.update();

    // Legend.
    var legend = document.getElementById('legend');
    function hex(c) { return '#' + ('000000' + c.toString(16)).slice(-6); }
    [['arm (link geometry)', COLOURS.arm, ''], ['obstacles in force', COLOURS.obstacle, ''],
      ['hazard zone', COLOURS.hazard, ''], ['forbidden zone', COLOURS.forbidden, ''],
      ['initial estimate', COLOURS.estimate, 'dash'], ['initial plan, tip', COLOURS.plan, 'line'],
      ['executed, tip', COLOURS.executed, 'line'], ['roadmap node tips', COLOURS.nodes, ''],
      ['start / goal', COLOURS.start, '']].forEach(function (e) {
      var row = document.createElement('div'), sw = document.createElement('i');
      sw.className = e[2];
      sw.style.background = hex(e[1]);
      row.appendChild(sw);
      row.appendChild(document.createTextNode(e[0]));
      legend.appendChild(row);
    });

    // Timeline.
    var T = frames > 0 ? F.t[frames - 1] : 0;
    var slider = document.getElementById('slider');
    slider.max = String(T);
    var marks = document.getElementById('marks');
    D.replans.forEach(function (r) {
      var m = document.createElement('span');
      m.style.left = (T > 0 ? 100 * r.t / T : 0) + '%';
      m.title = 'replan at ' + r.t.toFixed(2) + ' s: ' + (r.events || r.trigger) + ' (' + r.motion + ')';
      marks.appendChild(m);
    });

    // The plot: series a (power) and b (cumulative energy) per joint, side by side.
    var plot = document.getElementById('plot'), pctx = plot.getContext('2d');
    var panels = [];
    function frameAt(t) {
      var lo = 0, hi = frames - 1;
      while (lo < hi) {
        var mid = (lo + hi + 1) >> 1;
        if (F.t[mid] <= t) { lo = mid; } else { hi = mid - 1; }
      }
      return lo;
    }
    function drawPlots() {
      var dpr = window.devicePixelRatio || 1, W = plot.clientWidth, H = plot.clientHeight;
      plot.width = Math.round(W * dpr);
      plot.height = Math.round(H * dpr);
      pctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      pctx.fillStyle = '#fff';
      pctx.fillRect(0, 0, W, H);
      panels = [];
      [['a', D.series.a_label], ['b', D.series.b_label]].forEach(function (spec, p) {
        var ys = D.series[spec[0]], lo = Infinity, hi = -Infinity;
        for (var k = 0; k < ys.length; ++k) { lo = Math.min(lo, ys[k]); hi = Math.max(hi, ys[k]); }
        if (!(hi > lo)) { lo -= 1; hi += 1; }
        var yt = niceTicks(lo, hi, 5), xt = niceTicks(0, Math.max(T, 1e-3), 6);
        var y0 = Math.min(lo, yt.ticks[0]), y1 = Math.max(hi, yt.ticks[yt.ticks.length - 1]);
        var box = { x: p * W / 2 + 58, y: 40, w: W / 2 - 76, h: H - 72, y0: y0, y1: y1 };
        panels.push(box);
        var X = function (t) { return box.x + box.w * (T > 0 ? t / T : 0); };
        var Yp = function (v) { return box.y + box.h * (1 - (v - y0) / (y1 - y0)); };
        pctx.strokeStyle = '#e0e0e0';
        pctx.fillStyle = '#424242';
        pctx.font = '11px sans-serif';
        pctx.lineWidth = 1;
        pctx.textAlign = 'right';
        yt.ticks.forEach(function (v) {
          pctx.beginPath(); pctx.moveTo(box.x, Yp(v)); pctx.lineTo(box.x + box.w, Yp(v)); pctx.stroke();
          pctx.fillText(tickText(v, yt.step), box.x - 5, Yp(v) + 4);
        });
        pctx.textAlign = 'center';
        xt.ticks.forEach(function (t) {
          if (t > T + 1e-9) { return; }
          pctx.fillText(tickText(t, xt.step), X(t), box.y + box.h + 14);
        });
        pctx.fillText('time [s]', box.x + box.w / 2, box.y + box.h + 28);
        pctx.textAlign = 'left';
        pctx.font = '12px sans-serif';
        pctx.fillText(spec[1] + ' per joint', box.x, 33);
        pctx.strokeStyle = '#9e9e9e';
        pctx.strokeRect(box.x, box.y, box.w, box.h);
        D.replans.forEach(function (r) {
          pctx.save();
          pctx.setLineDash([4, 3]);
          pctx.strokeStyle = '#c62828';
          pctx.beginPath(); pctx.moveTo(X(r.t), box.y); pctx.lineTo(X(r.t), box.y + box.h); pctx.stroke();
          pctx.restore();
        });
        for (var j = 0; j < n; ++j) {
          pctx.strokeStyle = PALETTE[j % 10];
          pctx.lineWidth = 1.4;
          pctx.beginPath();
          for (var r = 0; r < frames; ++r) {
            var x = X(F.t[r]), y = Yp(ys[r * n + j]);
            if (r) { pctx.lineTo(x, y); } else { pctx.moveTo(x, y); }
          }
          pctx.stroke();
        }
      });
      // Joint legend across the top, centred.
      pctx.font = '11px sans-serif';
      pctx.textAlign = 'left';
      for (var j = 0; j < n; ++j) {
        var lx = W / 2 - 35 * n + 70 * j;
        pctx.fillStyle = PALETTE[j % 10];
        pctx.fillRect(lx, 9, 14, 3);
        pctx.fillStyle = '#424242';
        pctx.fillText('joint ' + (j + 1), lx + 18, 14);
      }
      plotImage = pctx.getImageData(0, 0, plot.width, plot.height);
    }
    var plotImage = null;
    function drawCursor(t, k) {
      if (!plotImage) { return; }
      pctx.putImageData(plotImage, 0, 0);
      panels.forEach(function (box, p) {
        var x = box.x + box.w * (T > 0 ? t / T : 0);
        pctx.strokeStyle = '#212121';
        pctx.lineWidth = 1.5;
        pctx.beginPath(); pctx.moveTo(x, box.y); pctx.lineTo(x, box.y + box.h); pctx.stroke();
        var ys = D.series[p ? 'b' : 'a'], total = 0;
        for (var j = 0; j < n; ++j) { total += ys[k * n + j]; }
        pctx.fillStyle = '#212121';
        pctx.textAlign = 'right';
        pctx.fillText('Σ ' + total.toFixed(1), box.x + box.w - 4, box.y + 13);
      });
    }

    // Playback.
    var params = {};
    location.hash.replace(/^#/, '').split('&').forEach(function (kv) {
      var p = kv.split('=');
      if (p[0]) { params[p[0]] = p.length > 1 ? p[1] : '1'; }
    });
    var state = { t: params.t !== undefined ? Math.min(Math.max(parseFloat(params.t) || 0, 0), T) : 0,
                  playing: params.pause === undefined && params.t === undefined,
                  speed: 1, last: null };
    var play = document.getElementById('play');
    function setPlaying(on) {
      state.playing = on;
      state.last = null;
      play.textContent = on ? 'Pause' : (state.t >= T ? 'Replay' : 'Play');
    }
    play.addEventListener('click', function () {
      if (!state.playing && state.t >= T) { state.t = 0; }
      setPlaying(!state.playing);
    });
    document.getElementById('speed').addEventListener('change', function (e) {
      state.speed = parseFloat(e.target.value);
    });
    slider.addEventListener('input', function () {
      state.t = parseFloat(slider.value);
      setPlaying(false);
      update();
    });
    function seekFromPlot(e) {
      var rect = plot.getBoundingClientRect(), x = e.clientX - rect.left;
      panels.forEach(function (box) {
        if (x >= box.x && x <= box.x + box.w) {
          state.t = T * (x - box.x) / box.w;
          setPlaying(false);
          update();
        }
      });
    }
    plot.addEventListener('mousedown', seekFromPlot);
    plot.addEventListener('mousemove', function (e) { if (e.buttons & 1) { seekFromPlot(e); } });
    document.getElementById('show-nodes').addEventListener('change', function (e) {
      nodes.visible = e.target.checked; render();
    });
    document.getElementById('show-paths').addEventListener('change', function (e) {
      paths.visible = e.target.checked; render();
    });
    document.getElementById('show-estimate').addEventListener('change', function (e) {
      objects.forEach(function (o) { if (o.userData.role === 'estimate') { o.visible = e.target.checked; } });
      render();
    });
    var timeText = document.getElementById('time');
    function update() {
      var k = frameAt(state.t);
      placeArm(k);
      showWorld(state.t);
      slider.value = String(state.t);
      timeText.textContent = 't = ' + state.t.toFixed(2) + ' / ' + T.toFixed(2) + ' s';
      drawCursor(state.t, k);
      render();
    }
    var rendered = false;
    function render() {
      renderer.render(scene, camera);
      if (!rendered) {
        rendered = true;
        var rect = renderer.domElement.getBoundingClientRect();
        status.dataset.ms = performance.now().toFixed(0);
        status.dataset.canvas = [rect.left, rect.top, rect.width, rect.height].map(Math.round).join(',');
        if (status.dataset.state !== 'error') { status.dataset.state = 'rendered'; }
        document.title = D.name + ' — armplan viewer';
      }
    }
    function resize() {
      renderer.setSize(host.clientWidth, host.clientHeight);
      camera.aspect = host.clientWidth / Math.max(1, host.clientHeight);
      camera.updateProjectionMatrix();
      drawPlots();
      update();
    }
    window.addEventListener('resize', resize);
    controls.addEventListener('change', render);
    function tick(now) {
      if (state.playing) {
        if (state.last !== null) { state.t += (now - state.last) / 1000 * state.speed; }
        state.last = now;
        if (state.t >= T) { state.t = T; setPlaying(false); }
        update();
      }
      requestAnimationFrame(tick);
    }
    setPlaying(state.playing);
    resize();
    requestAnimationFrame(tick);
  }

  try {
    main();
  } catch (e) {
    fail(e && e.stack ? e.stack : e);
    throw e;
  }
})();
