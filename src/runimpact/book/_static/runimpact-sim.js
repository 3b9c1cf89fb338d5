/*
 * runimpact-sim: simulate a mass-spring-damper model of running impact in the
 * browser (or in Node.js), with the library's integrator and metrics.
 *
 * The model is a JavaScript object printed from the model's SymPy equations
 * by runimpact.jscodegen.javascript_model() ({nState, params, velocity,
 * masses, gravity, G, defaults, rhs, grf, out}).  This file holds
 *
 *   dopri5(model, y0, p, tEnd, dtOut, rtol, atol, hMax, maxSteps, stop)
 *       a line-by-line port of runimpact.integrate.dopri5: the Dormand-Prince
 *       5(4) pair with the step-size control of scipy's RK45 (safety 0.9,
 *       factors 0.2-10, RMS error norm), the same initial step, the same
 *       4th-order dense output (by Horner's rule from a per-step
 *       polynomial) on the grid i*dtOut and the same take-off
 *       event (the GRF falling to zero after contact, 60 bisections on the
 *       dense output);
 *   simulate(model, p, settings)
 *       runimpact.simulate's defaults (dt 1e-4 s, rtol 1e-8, atol 1e-10,
 *       h_max 1e-3 s, stop at take-off), its failure statuses and its
 *       output-resolution check (status -5);
 *   findPeaks, impactPeak, impactTransient, activePeak, loadingRateMax,
 *   loadingRate2080
 *       ports of scipy.signal.find_peaks (local maxima with plateaus, and
 *       topographic prominence) and of runimpact.metrics.impact_peak,
 *       impact_transient, active_peak, loading_rate_max and
 *       loading_rate_20_80 (same rules,
 *       same defaults: prominence 2 % of the maximum, impact within 0.1 s).
 *
 *   periodicGait(model, p, opts)
 *       the touchdown-angle search of
 *       runimpact.studies.one_body_models.periodic_gaits (the same bracket and
 *       Illinois iterations) for one condition of a spring-mass model: the
 *       angle that makes the stance symmetric, the take-off vertical velocity
 *       mirroring the touchdown one; each trial angle is one dopri5 run to
 *       take-off (the take-off state from the integrator's event).
 *
 * tests/test_jscodegen.py runs this file under Node.js against the Python
 * library; tests/test_browser.py runs it in Chromium.
 */
(function (root, factory) {
  "use strict";
  var api = factory();
  if (typeof module === "object" && module.exports) { module.exports = api; }
  if (typeof window !== "undefined") {
    if (!window.runimpactSim || window.runimpactSim.version < api.version) {
      window.runimpactSim = api;
    }
  }
}(this, function () {
  "use strict";
  var VERSION = 1;

  // Helpers of the generated model functions (NaN in, NaN out), as in the
  // generated Python source.  Global so that model functions built with
  // new Function / eval see them.
  var G_ = (typeof globalThis !== "undefined") ? globalThis : window;
  G_._fmax = function (a, b) { return (a > b || a !== a) ? a : b; };
  G_._fmin = function (a, b) { return (a < b || a !== a) ? a : b; };
  G_._sign = function (a) { return a > 0 ? 1.0 : (a < 0 ? -1.0 : (a === 0 ? 0.0 : a)); };
  G_._heaviside = function (a, h0) { return a > 0 ? 1.0 : (a < 0 ? 0.0 : (a === 0 ? h0 : a)); };

  var STATUS_MESSAGES = {
    "0": "reached the end time",
    "1": "stopped at take-off",
    "-1": "exceeded the maximum number of steps",
    "-2": "step size fell below the resolution of time (the problem may be stiff or singular)",
    "-3": "the state or its derivative became non-finite (NaN or infinity)",
    "-4": "the run could not start: the first step is below the resolution of time",
    "-5": "the output grid does not resolve the GRF peak",
    "-6": "the output would be too large"
  };
  var MAX_EVENTS = 256;
  var PEAK_RESOLUTION = 0.05;

  // Dormand & Prince (1980) coefficients, as in scipy.integrate.RK45.
  var C = [0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0];
  var A = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]
  ];
  var B = [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84];
  var E = [-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40];
  var P = [
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]
  ];
  var SAFETY = 0.9, MIN_FACTOR = 0.2, MAX_FACTOR = 10.0;
  var EPS = 2.220446049250313e-16;

  function norm(x, n) {        // sqrt(mean(x * x))
    var s = 0.0;
    for (var j = 0; j < n; j++) { s += x[j] * x[j]; }
    return Math.sqrt(s / n);
  }

  // The step's dense-output polynomial: Q[k][j] = h sum_i K[i][j] P[i][k]
  // (row 1 of P is zero), once per accepted step, as runimpact.integrate does.
  function denseCoefficients(K, h, Q, n) {
    for (var k = 0; k < 4; k++) {
      for (var j = 0; j < n; j++) {
        var acc = K[0][j] * P[0][k];
        for (var i = 2; i < 7; i++) { acc += K[i][j] * P[i][k]; }
        Q[k][j] = h * acc;
      }
    }
  }

  // y(t + theta h) by Horner's rule, as runimpact.integrate's _dense.
  function dense(y, Q, theta, out, n) {
    for (var j = 0; j < n; j++) {
      out[j] = y[j] + theta * (Q[0][j] + theta * (Q[1][j] + theta * (Q[2][j] + theta * Q[3][j])));
    }
  }

  /* Port of runimpact.integrate.dopri5.  Returns {t, y (array of rows),
   * status, nfev, takeoffs, peak: [F_max at steps (N), its time (s)]}. */
  function dopri5(model, y0, p, tEnd, dtOut, rtol, atol, hMax, maxSteps, stopAtTakeoff) {
    var n = y0.length;
    var rhs = model.rhs, grf = model.grf;
    var nOut = Math.floor(tEnd / dtOut + 1e-9) + 2;
    var tOut = [0.0], yOut = [];
    var ev = [];
    var peak = [0.0, 0.0];
    var K = [], Q = [], j, r, s;
    for (s = 0; s < 7; s++) { K.push(new Float64Array(n)); }
    for (s = 0; s < 4; s++) { Q.push(new Float64Array(n)); }
    var y = Float64Array.from(y0);
    var yNew = new Float64Array(n), yTmp = new Float64Array(n);
    var err = new Float64Array(n), scale = new Float64Array(n), tmp = new Float64Array(n);
    var t = 0.0;
    yOut.push(Float64Array.from(y));
    function result(status, nfev) {
      return {t: tOut, y: yOut, status: status, nfev: nfev, takeoffs: ev, peak: peak};
    }
    for (j = 0; j < n; j++) { if (!isFinite(y[j])) { return result(-3, 0); } }
    rhs(t, y, p, K[0]);
    var nfev = 1;
    for (j = 0; j < n; j++) { if (!isFinite(K[0][j])) { return result(-3, nfev); } }
    for (j = 0; j < n; j++) { scale[j] = atol + Math.abs(y[j]) * rtol; }
    for (j = 0; j < n; j++) { tmp[j] = y[j] / scale[j]; }
    var d0 = norm(tmp, n);
    for (j = 0; j < n; j++) { tmp[j] = K[0][j] / scale[j]; }
    var d1 = norm(tmp, n);
    var h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = Math.min(h0, tEnd);
    if (!(h0 > 0.0 && isFinite(h0))) { return result(-4, nfev); }
    for (j = 0; j < n; j++) { yTmp[j] = y[j] + h0 * K[0][j]; }
    rhs(t + h0, yTmp, p, K[1]);
    nfev += 1;
    for (j = 0; j < n; j++) { tmp[j] = (K[1][j] - K[0][j]) / scale[j]; }
    var d2 = norm(tmp, n) / h0;
    var h1;
    if (d1 <= 1e-15 && d2 <= 1e-15) {
      h1 = Math.max(1e-6, h0 * 1e-3);
    } else {
      h1 = Math.pow(0.01 / Math.max(d1, d2), 1 / 5);
    }
    var h = Math.min(100 * h0, h1, hMax);
    if (!(h > 0.0 && isFinite(h))) { return result(-4, nfev); }

    var iOut = 1;
    var nextOut = dtOut;
    var status = 0;
    var f0 = grf(y, p);
    var inContact = f0 > 0.0;
    if (f0 > 0.0) { peak[0] = f0; }
    var steps = 0;
    var rejected = false;
    var errExp = -1.0 / 5.0;
    var en, acc, e;
    while (t < tEnd) {
      if (steps >= maxSteps) { status = -1; break; }
      steps += 1;
      if (!(h > 4.0 * EPS * Math.abs(t)) || h <= 0.0) { status = -2; break; }
      if (t + h > tEnd) { h = tEnd - t; }
      for (s = 1; s < 6; s++) {
        for (j = 0; j < n; j++) {
          acc = y[j];
          for (r = 0; r < s; r++) { acc += h * A[s][r] * K[r][j]; }
          yTmp[j] = acc;
        }
        rhs(t + C[s] * h, yTmp, p, K[s]);
      }
      for (j = 0; j < n; j++) {
        acc = y[j];
        for (r = 0; r < 6; r++) { acc += h * B[r] * K[r][j]; }
        yNew[j] = acc;
      }
      rhs(t + h, yNew, p, K[6]);
      nfev += 6;
      var finite = true;
      for (j = 0; j < n; j++) {
        e = 0.0;
        for (r = 0; r < 7; r++) { e += E[r] * K[r][j]; }
        err[j] = h * e;
        scale[j] = atol + Math.max(Math.abs(y[j]), Math.abs(yNew[j])) * rtol;
        if (!(isFinite(yNew[j]) && isFinite(K[6][j]))) { finite = false; }
      }
      if (!finite) {
        if (h > 1e-12) { h *= 0.25; continue; }
        status = -3;
        break;
      }
      for (j = 0; j < n; j++) { tmp[j] = err[j] / scale[j]; }
      en = norm(tmp, n);
      if (!isFinite(en)) { h *= 0.25; rejected = true; continue; }
      if (en > 1.0) {
        h *= Math.max(MIN_FACTOR, SAFETY * Math.pow(en, errExp));
        rejected = true;
        continue;
      }
      // Accepted step [t, t + h].
      var tNew = t + h;
      denseCoefficients(K, h, Q, n);
      var fNew = grf(yNew, p);
      if (fNew > peak[0]) { peak[0] = fNew; peak[1] = tNew; }
      var stop = false;
      var tStop = tNew;
      var hi = 1.0;
      if (inContact && fNew <= 0.0) {
        var lo = 0.0;
        hi = 1.0;
        for (var it = 0; it < 60; it++) {
          var mid = 0.5 * (lo + hi);
          dense(y, Q, mid, yTmp, n);
          if (grf(yTmp, p) > 0.0) { lo = mid; } else { hi = mid; }
        }
        tStop = t + hi * h;
        if (ev.length < MAX_EVENTS) { ev.push(tStop); }
        inContact = false;
        stop = stopAtTakeoff;
      } else if (fNew > 0.0) {
        inContact = true;
      }
      var tLim = stop ? tStop : tNew;
      while (nextOut <= tLim + 1e-12 * dtOut && iOut < nOut - 1) {
        var theta = (nextOut - t) / h;
        if (theta > 1.0) { theta = 1.0; }
        var row = new Float64Array(n);
        dense(y, Q, theta, row, n);
        tOut.push(nextOut);
        yOut.push(row);
        iOut += 1;
        nextOut = iOut * dtOut;
      }
      if (stop) {
        if (tOut[iOut - 1] < tStop) {
          var last = new Float64Array(n);
          dense(y, Q, hi, last, n);
          tOut.push(tStop);
          yOut.push(last);
          iOut += 1;
        }
        status = 1;
        break;
      }
      t = tNew;
      for (j = 0; j < n; j++) { y[j] = yNew[j]; K[0][j] = K[6][j]; }
      var factor;
      if (en === 0.0) {
        factor = MAX_FACTOR;
      } else {
        factor = Math.min(MAX_FACTOR, SAFETY * Math.pow(en, errExp));
      }
      if (rejected) { factor = Math.min(1.0, factor); }
      rejected = false;
      h = Math.min(h * factor, hMax);
    }
    if (status === 0 && tOut[iOut - 1] < t - 1e-12) {
      tOut.push(t);
      yOut.push(Float64Array.from(y));
      iOut += 1;
    }
    return result(status, nfev);
  }

  /* The parameter vector of a model from its defaults and overrides {name: SI value}. */
  function parameters(model, overrides) {
    var p = Float64Array.from(model.defaults);
    if (overrides) {
      for (var k in overrides) {
        if (Object.prototype.hasOwnProperty.call(overrides, k)) {
          var i = model.params.indexOf(k);
          if (i < 0) { throw new Error("unknown parameter " + k + " of model " + model.name); }
          p[i] = overrides[k] === null ? NaN : overrides[k];      // null: no value
        }
      }
    }
    return p;
  }

  function bodyWeight(model, p) {
    var m = 0.0;
    for (var i = 0; i < model.masses.length; i++) { m += p[model.masses[i]]; }
    var g = model.gravity === null ? model.G : p[model.gravity];
    return g * m;
  }

  /* Kinetic energy of the bodies [J] in state y (one mass per coordinate). */
  function kinetic(model, p, y) {
    var n = model.nState / 2, e = 0.0;
    for (var i = 0; i < n; i++) {
      var m = p[model.masses[Math.min(i, model.masses.length - 1)]];
      e += 0.5 * m * y[n + i] * y[n + i];
    }
    return e;
  }

  /* Simulate from touchdown, as runimpact.simulate (same defaults).  Returns
   * {ok, status, message, t (s), grf (N), outputs {name: array}, x (rows of
   * displacements, m), takeoffs (s), bodyWeight (N), nfev}. */
  function simulate(model, p, settings) {
    settings = settings || {};
    var tEnd = settings.tEnd === undefined ? 0.3 : settings.tEnd;
    var dt = settings.dt === undefined ? 1e-4 : settings.dt;
    var rtol = settings.rtol === undefined ? 1e-8 : settings.rtol;
    var atol = settings.atol === undefined ? 1e-10 : settings.atol;
    var hMax = settings.hMax === undefined ? 1e-3 : settings.hMax;
    var maxSteps = settings.maxSteps === undefined ? 1000000 : settings.maxSteps;
    var stop = settings.stopAtTakeoff === undefined ? true : settings.stopAtTakeoff;
    var accelerations = settings.accelerations === undefined ? true : settings.accelerations;
    var n = model.nState / 2;
    var y0 = new Float64Array(model.nState);
    for (var i = 0; i < n; i++) { y0[n + i] = p[model.velocity[i]]; }
    var run = dopri5(model, y0, p, tEnd, dt, rtol, atol, hMax, maxSteps, stop);
    var out = {ok: run.status >= 0, status: run.status, message: STATUS_MESSAGES[String(run.status)],
               t: run.t, takeoffs: run.takeoffs, nfev: run.nfev, bodyWeight: bodyWeight(model, p)};
    if (!out.ok) { return out; }
    var m = run.t.length, no = model.outputs.length;
    var cols = [], k;
    for (k = 0; k < no; k++) { cols.push(new Float64Array(m)); }
    var o = new Float64Array(no), dy = new Float64Array(model.nState);
    var x = [], a1 = new Float64Array(m);
    var fMax = -Infinity, finite = true;
    for (i = 0; i < m; i++) {
      model.out(run.y[i], p, o);
      for (k = 0; k < no; k++) { cols[k][i] = o[k]; if (!isFinite(o[k])) { finite = false; } }
      if (o[0] > fMax) { fMax = o[0]; }
      if (accelerations) {
        model.rhs(0.0, run.y[i], p, dy);        // accelerations, as runimpact.simulate
        for (k = n; k < 2 * n; k++) { if (!isFinite(dy[k])) { finite = false; } }
        a1[i] = dy[n];
      }
      x.push(run.y[i].subarray(0, n));
    }
    if (!finite) {
      out.ok = false; out.status = -3;
      out.message = "the outputs are not finite (a singular configuration)";
      return out;
    }
    if (run.peak[0] > 0 && fMax < (1 - PEAK_RESOLUTION) * run.peak[0]) {
      out.ok = false; out.status = -5; out.message = STATUS_MESSAGES["-5"];
      return out;
    }
    out.outputs = {};
    for (k = 0; k < no; k++) { out.outputs[model.outputs[k]] = cols[k]; }
    out.grf = cols[0];
    out.x = x;
    out.a1 = a1;
    out.y = run.y;
    out.kineticEnergy = [kinetic(model, p, run.y[0]), kinetic(model, p, run.y[m - 1])];
    return out;
  }

  // ------------------------------------------------------------------ metrics
  /* scipy.signal._peak_finding_utils._local_maxima_1d: midpoints of maxima
   * (plateaus included). */
  function localMaxima(x) {
    var peaks = [];
    var i = 1, iMax = x.length - 1;
    while (i < iMax) {
      if (x[i - 1] < x[i]) {
        var ahead = i + 1;
        while (ahead < iMax && x[ahead] === x[i]) { ahead += 1; }
        if (x[ahead] < x[i]) {
          peaks.push(Math.floor((i + ahead - 1) / 2));
          i = ahead;
        }
      }
      i += 1;
    }
    return peaks;
  }

  /* scipy.signal.peak_prominences (no window). */
  function prominence(x, peak) {
    var iMin = 0, iMax = x.length - 1;
    var i = peak, leftMin = x[peak];
    while (iMin <= i && x[i] <= x[peak]) {
      if (x[i] < leftMin) { leftMin = x[i]; }
      i -= 1;
    }
    i = peak;
    var rightMin = x[peak];
    while (i <= iMax && x[i] <= x[peak]) {
      if (x[i] < rightMin) { rightMin = x[i]; }
      i += 1;
    }
    return x[peak] - Math.max(leftMin, rightMin);
  }

  /* scipy.signal.find_peaks(x, prominence=minProminence): indices. */
  function findPeaks(x, minProminence) {
    var all = localMaxima(x), keep = [];
    for (var k = 0; k < all.length; k++) {
      if (minProminence <= prominence(x, all[k])) { keep.push(all[k]); }
    }
    return keep;
  }

  function argmax(f) {
    var i = 0;
    for (var k = 1; k < f.length; k++) { if (f[k] > f[i]) { i = k; } }
    return i;
  }

  var TINY = 2.2250738585072014e-308;
  var IMPACT_MIN_PROMINENCE = 0.02, IMPACT_MAX_TIME = 0.1;

  /* runimpact.metrics.impact_peak: {time (s), value (N), index} or null. */
  function impactPeak(t, f, opts) {
    opts = opts || {};
    var rule = opts.rule || "measured";
    var minProm = opts.minProminence === undefined ? IMPACT_MIN_PROMINENCE : opts.minProminence;
    var maxTime = opts.maxTime === undefined ? IMPACT_MAX_TIME : opts.maxTime;
    var iMax = argmax(f), fmax = f[iMax];
    if (!(fmax > 0)) { return null; }
    var peaks = findPeaks(f, Math.max(minProm * fmax, TINY));
    if (peaks.length === 0) { return null; }
    var i = peaks[0];
    if (maxTime !== null && t[i] - t[0] > maxTime) { return null; }
    if (i < iMax && f[i] < fmax) { return {time: t[i], value: f[i], index: i}; }
    if (rule === "simulated" && peaks.length > 1) { return {time: t[i], value: f[i], index: i}; }
    return null;
  }

  /* runimpact.metrics.active_peak with a known impact peak (or null). */
  function activePeak(t, f, impact, opts) {
    opts = opts || {};
    var i;
    if (impact === null || impact === undefined) {
      i = argmax(f);
      return {time: t[i], value: f[i], index: i};
    }
    var frac = opts.minProminence === undefined ? IMPACT_MIN_PROMINENCE : opts.minProminence;
    var peaks = findPeaks(f, Math.max(frac * f[argmax(f)], TINY));
    var best = -1;
    for (var k = 0; k < peaks.length; k++) {
      if (peaks[k] > impact.index && (best < 0 || f[peaks[k]] > f[best])) { best = peaks[k]; }
    }
    if (best >= 0) {
      i = best;
    } else if (impact.index + 1 < f.length) {
      i = impact.index + 1 + argmax(f.subarray ? f.subarray(impact.index + 1) : f.slice(impact.index + 1));
    } else {
      i = impact.index;
    }
    return {time: t[i], value: f[i], index: i};
  }

  /* numpy.gradient(f, t) for non-uniform t (second order inside, first at the ends). */
  function gradient(f, t) {
    var n = f.length, g = new Float64Array(n);
    for (var i = 1; i < n - 1; i++) {
      var dx1 = t[i] - t[i - 1], dx2 = t[i + 1] - t[i];
      var a = -dx2 / (dx1 * (dx1 + dx2));
      var b = (dx2 - dx1) / (dx1 * dx2);
      var c = dx1 / (dx2 * (dx1 + dx2));
      g[i] = a * f[i - 1] + b * f[i] + c * f[i + 1];
    }
    g[0] = (f[1] - f[0]) / (t[1] - t[0]);
    g[n - 1] = (f[n - 1] - f[n - 2]) / (t[n - 1] - t[n - 2]);
    return g;
  }

  /* The peak the rise goes to: impact peak (measured rule) or the active peak. */
  function risePeak(t, f) {
    var p = impactPeak(t, f);
    return p !== null ? p : activePeak(t, f, null);
  }

  /* runimpact.metrics.loading_rate_max [N/s] (max dF/dt up to the rise peak). */
  function loadingRateMax(t, f, until) {
    if (until === undefined || until === null) { until = risePeak(t, f).time; }
    var g = gradient(f, t), best = -Infinity;
    for (var i = 0; i < t.length; i++) { if (t[i] <= until && g[i] > best) { best = g[i]; } }
    return best;
  }

  function crossingUp(t, f, level, stop) {
    for (var j = 0; j <= stop; j++) {
      if (f[j] >= level) {
        if (j === 0) { return t[0]; }
        return t[j - 1] + (level - f[j - 1]) * (t[j] - t[j - 1]) / (f[j] - f[j - 1]);
      }
    }
    return NaN;
  }

  /* runimpact.metrics.loading_rate_20_80 [N/s] (to the given or the rise peak). */
  function loadingRate2080(t, f, peak) {
    if (peak === undefined || peak === null) { peak = risePeak(t, f); }
    var ip = peak.index;
    if (ip === 0) { return NaN; }
    var ftd = f[0], rise = f[ip] - ftd;
    if (!(rise > 0)) { return NaN; }
    var lo = ftd + 0.2 * rise, hi = ftd + 0.8 * rise;
    return (hi - lo) / (crossingUp(t, f, hi, ip) - crossingUp(t, f, lo, ip));
  }

  /* Port of runimpact.metrics._shoulder: the first local minimum of dF/dt
   * after its maximum, before the active peak and within maxTime, where dF/dt
   * has fallen to maxSlopeFraction of that maximum. */
  function shoulder(t, f, maxTime, maxSlopeFraction) {
    var iAct = argmax(f), g = gradient(f, t), n = t.length;
    var last = iAct;
    if (maxTime !== null) {
      var lim = t[0] + maxTime, right = 0;
      while (right < n && t[right] <= lim) { right++; }   // searchsorted(..., "right")
      last = Math.min(iAct, right);
    }
    if (last < 3) { return null; }
    var iLr = 0;
    for (var k = 1; k < last; k++) { if (g[k] > g[iLr]) { iLr = k; } }
    if (g[iLr] <= 0) { return null; }
    for (var i = Math.max(iLr, 1); i < last - 1; i++) {
      if (g[i] <= g[i - 1] && g[i] < g[i + 1] && g[i] <= maxSlopeFraction * g[iLr]) {
        return {time: t[i], value: f[i], index: i, kind: "shoulder"};
      }
    }
    return null;
  }

  /* Port of runimpact.metrics.impact_transient: {time, value, index, kind} or null. */
  function impactTransient(t, f, opts) {
    opts = opts || {};
    var rule = opts.rule || "measured";
    var minForce = opts.minForce || 0.0;
    var minProm = opts.minProminence === undefined ? IMPACT_MIN_PROMINENCE : opts.minProminence;
    var maxTime = opts.maxTime === undefined ? IMPACT_MAX_TIME : opts.maxTime;
    var frac = opts.maxSlopeFraction === undefined ? 0.25 : opts.maxSlopeFraction;
    var n = t.length;
    if (minForce > 0.0) {
      var i0 = -1;
      for (var k = 0; k < n; k++) { if (f[k] >= minForce) { i0 = k; break; } }
      if (i0 < 0 || i0 >= n - 3) { return null; }
      if (i0 > 0) {
        var rest = maxTime === null ? null : maxTime - (t[i0] - t[0]);
        if (rest !== null && rest <= 0.0) { return null; }
        var tr = impactTransient(t.slice(i0), f.slice(i0), {rule: rule, minForce: 0.0,
          minProminence: minProm, maxTime: rest, maxSlopeFraction: frac});
        return tr === null ? null :
          {time: tr.time, value: tr.value, index: tr.index + i0, kind: tr.kind};
      }
    }
    var p = impactPeak(t, f, {minProminence: minProm, maxTime: maxTime});
    if (p !== null) { p.kind = "peak"; return p; }
    var sh = shoulder(t, f, maxTime, frac);
    if (sh !== null) { return sh; }
    if (rule === "simulated") {
      p = impactPeak(t, f, {rule: "simulated", minProminence: minProm, maxTime: maxTime});
      if (p !== null) { p.kind = "peak"; return p; }
    }
    return null;
  }

  /* Periodic stance of a spring-mass model: the touchdown angle p[angle]
   * [rad] for which the vertical velocity at take-off mirrors the touchdown
   * velocity p[velocity] (downward) [m/s].  A port of the search of
   * runimpact.studies.one_body_models.periodic_gaits: the root is bracketed
   * from opts.thetaMin and an upper angle opts.first raised by opts.step up
   * to opts.thetaMax, then refined by the Illinois method until
   * |v_y(take-off) + v_y0| < opts.tol [m/s] (or the bracket is narrower than
   * 1e-13 rad).  Python evaluates the take-off state by extrapolating its
   * output grid; here it is the integrator's take-off event (a difference of
   * order dt^3).  A run that does not take off within opts.tEnd counts as a
   * leg far too flat (residual -10 m/s), as in Python.
   *
   * opts: {angle, velocity (parameter names), state (index of the downward
   * vertical velocity in the state), thetaMin, thetaMax, first, step, tol,
   * maxIter, tEnd, rtol, atol, hMax, maxSteps}.
   * Returns {ok, theta, p (parameters with the angle), evaluations,
   * message}. */
  function periodicGait(model, p, opts) {
    opts = opts || {};
    function opt(name, value) { return opts[name] === undefined ? value : opts[name]; }
    var ia = model.params.indexOf(opt("angle", "theta0"));
    var iv = model.params.indexOf(opt("velocity", "vy0"));
    if (ia < 0 || iv < 0) { throw new Error("periodicGait: the model has no angle or velocity parameter"); }
    var state = opt("state", 3);
    var thetaMin = opt("thetaMin", 0.05), thetaMax = opt("thetaMax", 1.3);
    var first = opt("first", 0.6), step = opt("step", 0.2);
    var tol = opt("tol", 1e-9), maxIter = opt("maxIter", 60), tEnd = opt("tEnd", 1.0);
    var rtol = opt("rtol", 1e-8), atol = opt("atol", 1e-10), hMax = opt("hMax", 1e-3);
    var maxSteps = opt("maxSteps", 1000000);
    var q = Float64Array.from(p), vy0 = p[iv], n = model.nState / 2, evaluations = 0;
    var y0 = new Float64Array(model.nState);
    for (var i = 0; i < n; i++) { y0[n + i] = p[model.velocity[i]]; }
    function h(theta) {
      q[ia] = theta;
      evaluations += 1;
      // One output interval of tEnd: the steps do not depend on the output grid.
      var run = dopri5(model, y0, q, tEnd, tEnd, rtol, atol, hMax, maxSteps, true);
      if (run.status !== 1) { return -10.0; }
      var v = run.y[run.y.length - 1][state] + vy0;
      return isFinite(v) ? v : -10.0;
    }
    function fail(message) {
      return {ok: false, theta: NaN, p: null, evaluations: evaluations, message: message};
    }
    var lo = thetaMin, hLo = h(lo);
    if (!(hLo > 0)) { return fail("no symmetric stance above " + thetaMin + " rad"); }
    var hi = Math.min(first, thetaMax), hHi = h(hi);
    while (hHi > 0) {
      if (hi >= thetaMax) { return fail("no symmetric stance below " + thetaMax + " rad"); }
      lo = hi; hLo = hHi;
      hi = Math.min(hi + step, thetaMax);
      hHi = h(hi);
    }
    var side = 0, done = false, theta = 0.5 * (lo + hi);
    for (var it = 0; it < maxIter && !done; it++) {
      var th = (lo * hHi - hi * hLo) / (hHi - hLo);
      var hv = h(th);
      theta = th;
      done = Math.abs(hv) < tol || hi - lo < 1e-13;
      if (hv > 0) {
        lo = th; hLo = hv;
        if (side === 1) { hHi /= 2; }
        side = 1;
      } else {
        hi = th; hHi = hv;
        if (side === -1) { hLo /= 2; }
        side = -1;
      }
    }
    if (!done) { return fail("the search for a periodic step did not converge"); }
    q[ia] = theta;
    return {ok: true, theta: theta, p: q, evaluations: evaluations, message: ""};
  }

  /* Compile a model printed by runimpact.jscodegen (its source text). */
  function compileModel(source) {
    /* jshint evil: true */
    return (new Function("return (" + source + ");"))();
  }

  return {
    version: VERSION,
    STATUS_MESSAGES: STATUS_MESSAGES,
    dopri5: dopri5,
    simulate: simulate,
    parameters: parameters,
    bodyWeight: bodyWeight,
    findPeaks: findPeaks,
    impactPeak: impactPeak,
    impactTransient: impactTransient,
    activePeak: activePeak,
    gradient: gradient,
    loadingRateMax: loadingRateMax,
    loadingRate2080: loadingRate2080,
    compileModel: compileModel,
    periodicGait: periodicGait
  };
}));
