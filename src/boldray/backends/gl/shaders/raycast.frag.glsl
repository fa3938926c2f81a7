// The paper's pipeline for one pixel, on the GPU: the same stages, rules and constants as the
// reference renderer (backends/cpu/reference_stages.cpp), in fp32. Trilinear interpolation and
// table lookups are done by hand with texelFetch: hardware filtering uses 8-bit weights and
// would not match the reference. Compiled as GLSL 4.50 core and as GLSL ES 3.00 (WebGL2).
// ANATOMY_INTEGER (defined by the backend): the anatomy is an R16I texture (value − offset).

// ---- Camera and ray march ----
uniform vec3 uEyeWorld, uForwardWorld, uRightWorld, uUpWorld;
uniform vec2 uTanHalfFov;  // x: horizontal (× aspect), y: vertical
uniform vec2 uViewportSize;
uniform int uMode;  // 0 structural, 1 functional, 2 combined
uniform float uStepMm, uStepRatio, uTerminateAt;
uniform vec3 uBackground;
uniform int uClipCount;
uniform vec4 uClipPlanes[3];  // xyz: normal (world), w: offset (mm)
uniform bool uCutaway;
// Show-through (render/scene.h: ShowThrough): depth limit in mm (0: off), the veil's two ends.
uniform float uShowThroughMm;
uniform vec2 uVeil;

// ---- The anatomy layer ----
uniform bool uHasAnatomy;
uniform mat4 uAnatomyVoxelFromWorld;
uniform ivec3 uAnatomyDims;
#ifdef ANATOMY_INTEGER
uniform isampler3D uAnatomy;
uniform float uAnatomyOffset;
#else
uniform sampler3D uAnatomy;
#endif
uniform vec2 uWindow;  // min, max
uniform float uAnatomyOpacity;
uniform bool uAnatomyRgb;
uniform sampler3D uAnatomyColour;  // RGBA8: the voxel colour of RGB data
uniform bool uShading;
uniform float uFlatEpsilon;
uniform vec4 uShadingTerms;  // ambient, diffuse, specular, shininess (render/scene.h: Shading)
uniform sampler2D uOpacityTable;  // 1 row: OpacityTable's entries over [0, 1]
uniform sampler2D uColormaps;     // rows: anatomy, activity, negative activity
uniform bool uAnatomySkip;
uniform sampler3D uAnatomyCells;  // RG: value range per macrocell
uniform ivec3 uAnatomyCellCount;
uniform float uAnatomyCellVoxels;

// ---- The activity layer ----
uniform bool uHasFunctional;
uniform mat4 uFunctionalVoxelFromWorld;
uniform ivec3 uFunctionalDims;
uniform bool uHasDifference;  // uActivity holds current − baseline; else the current volume
uniform sampler3D uActivity;
uniform sampler3D uBaseline;
uniform vec2 uThresholds;  // positive (or |activity| with one map), negative
uniform bool uSignedMaps;  // a negative colour map is set
uniform float uThresholdFloor;  // transparent thresholds: shows from this fraction; 1: hard
uniform float uMaxMagnitude, uFunctionalOpacity;
uniform bool uHasOpacityMap;  // dual coding: the activity's opacity from this map
uniform mat4 uOpacityMapVoxelFromWorld;
uniform ivec3 uOpacityMapDims;
uniform vec2 uOpacityRange;  // |map| at zero and at full opacity
uniform sampler3D uOpacityMap;
uniform bool uMaximumProjection;
uniform bool uActivitySkip;
uniform sampler3D uActivityCells;
uniform ivec3 uActivityCellCount;
uniform float uActivityCellVoxels;
// A fractional time point: the later neighbour (and its cells), blended with weight uBlendWeight.
uniform bool uBlending;
uniform float uBlendWeight;
uniform sampler3D uNextActivity;
uniform sampler3D uNextActivityCells;

// ---- Overlay layers (render/scene.h: OverlayLayer), the last on top ----
const int kMaxOverlays = 8;
uniform int uOverlayCount;
uniform sampler3D uOverlays;        // R32F: the layers' volumes stacked along z
uniform sampler2D uOverlayColours;  // rows 2i, 2i + 1: layer i's colour maps (±), or its labels'
uniform mat4 uOverlayVoxelFromWorld[kMaxOverlays];
uniform ivec4 uOverlayBox[kMaxOverlays];    // xyz: dims, w: first slice in uOverlays
uniform vec4 uOverlayRules[kMaxOverlays];   // a map's thresholds (+, −), floor, maxMagnitude
uniform vec4 uOverlayLook[kMaxOverlays];    // opacity, labels (1) or a map (0), blend, signed

layout(location = 0) out vec4 fragColour;

const int kOpacityEntries = 1025;
const int kColormapEntries = 256;
const float kInfinity = 3.0e38;

struct Segment {
  bool hit;
  float tEnter, tExit;
};

// Stage 1 — ray setup: the ray's part inside the voxel box [-0.5, n-0.5]³, origin and direction
// already in that grid's voxel space (t stays a world distance).
Segment segmentInBox(vec3 o, vec3 d, ivec3 dims) {
  Segment s = Segment(false, 0.0, kInfinity);
  for (int a = 0; a < 3; ++a) {
    float lo = -0.5, hi = float(dims[a]) - 0.5;
    if (d[a] == 0.0) {
      if (o[a] < lo || o[a] > hi) return s;
      continue;
    }
    float ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    s.tEnter = max(s.tEnter, min(ta, tb));
    s.tExit = min(s.tExit, max(ta, tb));
  }
  s.hit = s.tExit > s.tEnter;
  return s;
}

int sampleCount(Segment s) {
  return s.hit ? int(ceil((s.tExit - s.tEnter) / uStepMm - 0.5)) : 0;
}

// The samples k that the clip planes keep (render/scene.cpp: clipSamples, the same rule).
struct SampleWindow {
  int first, last;
  bool keepInside;
};

int clampIndex(float k) { return int(clamp(k, -1.0e9, 1.0e9)); }

SampleWindow clipSamples(vec3 originWorld, vec3 directionWorld, float tFirst) {
  SampleWindow w = SampleWindow(-2000000000, 2000000000, !uCutaway);
  for (int i = 0; i < uClipCount; ++i) {
    vec3 n = uClipPlanes[i].xyz;
    float b = dot(n, directionWorld) * uStepMm;
    float a = dot(n, originWorld + directionWorld * tFirst) - uClipPlanes[i].w;
    float root = b != 0.0 ? -a / b : 0.0;
    if (!uCutaway) {
      if (b > 0.0)
        w.last = min(w.last, clampIndex(floor(root)));
      else if (b < 0.0)
        w.first = max(w.first, clampIndex(ceil(root)));
      else if (a > 0.0) {
        w.first = 2000000000;
        w.last = -2000000000;
      }
    } else {
      if (b > 0.0)
        w.first = max(w.first, clampIndex(floor(root)) + 1);
      else if (b < 0.0)
        w.last = min(w.last, clampIndex(ceil(root)) - 1);
      else if (a <= 0.0) {
        w.first = 2000000000;
        w.last = -2000000000;
      }
    }
  }
  return w;
}

bool keeps(SampleWindow w, int k) { return (k >= w.first && k <= w.last) == w.keepInside; }

// ---- Stage 2 — resample: trilinear in each volume's own voxel space ----

float anatomyVoxel(ivec3 p) {
#ifdef ANATOMY_INTEGER
  return float(texelFetch(uAnatomy, p, 0).r) + uAnatomyOffset;
#else
  return texelFetch(uAnatomy, p, 0).r;
#endif
}

// The 8 voxels around posVoxel and the weights (volume.cpp: sampleTrilinear): inside the box
// [-0.5, n-0.5]³ the edge voxels extend to its faces; outside it, false ("no data").
bool corners(vec3 posVoxel, ivec3 dims, out ivec3 i0, out ivec3 i1, out vec3 f) {
  vec3 n = vec3(dims);
  if (!all(greaterThanEqual(posVoxel, vec3(-0.5))) || !all(lessThanEqual(posVoxel, n - 0.5)))
    return false;
  vec3 c = clamp(posVoxel, vec3(0.0), n - 1.0);
  vec3 lo = floor(c);
  i0 = ivec3(lo);
  i1 = min(i0 + 1, dims - 1);
  f = c - lo;
  return true;
}

float blend(float v000, float v100, float v010, float v110, float v001, float v101, float v011,
            float v111, vec3 f) {
  float c00 = v000 * (1.0 - f.x) + v100 * f.x, c10 = v010 * (1.0 - f.x) + v110 * f.x;
  float c01 = v001 * (1.0 - f.x) + v101 * f.x, c11 = v011 * (1.0 - f.x) + v111 * f.x;
  float c0 = c00 * (1.0 - f.y) + c10 * f.y, c1 = c01 * (1.0 - f.y) + c11 * f.y;
  return c0 * (1.0 - f.z) + c1 * f.z;
}

float anatomyAt(ivec3 i0, ivec3 i1, vec3 f) {
  return blend(anatomyVoxel(i0), anatomyVoxel(ivec3(i1.x, i0.y, i0.z)),
               anatomyVoxel(ivec3(i0.x, i1.y, i0.z)), anatomyVoxel(ivec3(i1.x, i1.y, i0.z)),
               anatomyVoxel(ivec3(i0.x, i0.y, i1.z)), anatomyVoxel(ivec3(i1.x, i0.y, i1.z)),
               anatomyVoxel(ivec3(i0.x, i1.y, i1.z)), anatomyVoxel(i1), f);
}

vec3 colourAt(ivec3 i0, ivec3 i1, vec3 f) {
  vec3 v[8];
  for (int c = 0; c < 8; ++c) {
    ivec3 p = ivec3((c & 1) != 0 ? i1.x : i0.x, (c & 2) != 0 ? i1.y : i0.y,
                    (c & 4) != 0 ? i1.z : i0.z);
    v[c] = texelFetch(uAnatomyColour, p, 0).rgb;
  }
  vec3 c00 = mix(v[0], v[1], f.x), c10 = mix(v[2], v[3], f.x);
  vec3 c01 = mix(v[4], v[5], f.x), c11 = mix(v[6], v[7], f.x);
  return mix(mix(c00, c10, f.y), mix(c01, c11, f.y), f.z);
}

float functionalAt(sampler3D volume, ivec3 i0, ivec3 i1, vec3 f) {
  return blend(texelFetch(volume, i0, 0).r, texelFetch(volume, ivec3(i1.x, i0.y, i0.z), 0).r,
               texelFetch(volume, ivec3(i0.x, i1.y, i0.z), 0).r,
               texelFetch(volume, ivec3(i1.x, i1.y, i0.z), 0).r,
               texelFetch(volume, ivec3(i0.x, i0.y, i1.z), 0).r,
               texelFetch(volume, ivec3(i1.x, i0.y, i1.z), 0).r,
               texelFetch(volume, ivec3(i0.x, i1.y, i1.z), 0).r, texelFetch(volume, i1, 0).r, f);
}

// current − baseline at a world point; 0 outside the functional box ("no data").
float activityAt(vec3 posWorld) {
  vec3 p = (uFunctionalVoxelFromWorld * vec4(posWorld, 1.0)).xyz;
  ivec3 i0, i1;
  vec3 f;
  if (!corners(p, uFunctionalDims, i0, i1, f)) return 0.0;
  float value = functionalAt(uActivity, i0, i1, f);
  // Linear in the voxels, as the engine's interpolated volume: before + w·(after − before).
  if (uBlending) value += uBlendWeight * (functionalAt(uNextActivity, i0, i1, f) - value);
  return uHasDifference ? value : value - functionalAt(uBaseline, i0, i1, f);
}

// Dual coding's opacity factor at a world point (render/scene.h: opacityRamp); 0 outside the
// map or on NaN.
float opacityRampAt(vec3 posWorld) {
  vec3 p = (uOpacityMapVoxelFromWorld * vec4(posWorld, 1.0)).xyz;
  ivec3 i0, i1;
  vec3 f;
  if (!corners(p, uOpacityMapDims, i0, i1, f)) return 0.0;
  float value = functionalAt(uOpacityMap, i0, i1, f);
  if (isnan(value)) return 0.0;
  if (!(uOpacityRange.y > uOpacityRange.x)) return abs(value) >= uOpacityRange.y ? 1.0 : 0.0;
  return clamp((abs(value) - uOpacityRange.x) / (uOpacityRange.y - uOpacityRange.x), 0.0, 1.0);
}

// ---- Stages 3 and 4 — classify and colour (render/scene.h: the activity rules) ----

float opacityLookup(float t) {
  if (!(t >= 0.0 && t <= 1.0)) return 0.0;
  float x = t * float(kOpacityEntries - 1);
  int i = min(int(x), kOpacityEntries - 2);
  float f = x - float(i);
  return texelFetch(uOpacityTable, ivec2(i, 0), 0).r * (1.0 - f) +
         texelFetch(uOpacityTable, ivec2(i + 1, 0), 0).r * f;
}

vec3 colormapLookup(sampler2D table, int row, float t) {
  float x = clamp(isnan(t) || isinf(t) ? 0.0 : t, 0.0, 1.0) * float(kColormapEntries - 1);
  int i = min(int(x), kColormapEntries - 2);
  float f = x - float(i);
  vec3 a = texelFetch(table, ivec2(i, row), 0).rgb;
  vec3 b = texelFetch(table, ivec2(i + 1, row), 0).rgb;
  return a + (b - a) * f;
}

// The activity rules of one layer: the run's activity, or an overlay map's values.
struct ActivityRules {
  vec2 thresholds;  // positive (or |value| with one map), negative
  bool signedMaps;  // a negative colour map is set
  float fadeFloor;  // transparent thresholds: shows from this fraction; 1: hard
  float maxMagnitude, opacity;
};

ActivityRules runRules() {
  return ActivityRules(uThresholds, uSignedMaps, uThresholdFloor, uMaxMagnitude,
                       uFunctionalOpacity);
}

float thresholdFor(ActivityRules r, float activity) {
  return r.signedMaps && activity < 0.0 ? r.thresholds.y : r.thresholds.x;
}

float visibleFrom(ActivityRules r, float activity) {
  return thresholdFor(r, activity) * min(r.fadeFloor, 1.0);
}

bool activityShows(ActivityRules r, float activity) {
  float magnitude = abs(activity);
  return magnitude >= visibleFrom(r, activity) && magnitude != 0.0;
}

float thresholdFade(ActivityRules r, float magnitude, float threshold) {
  if (r.fadeFloor >= 1.0 || magnitude >= threshold) return 1.0;
  float low = threshold * r.fadeFloor;
  float s = clamp((magnitude - low) / (threshold - low), 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

bool activityCanShow(float low, float high) {
  return activityShows(runRules(), high) || activityShows(runRules(), low);
}

// A value's opacity (x) and normalized magnitude (y), by `r`'s rules; `weight`: dual coding's
// opacity factor at the point, below 0: the magnitude's.
vec2 activityOpacity(ActivityRules r, float activity, float weight) {
  if (!activityShows(r, activity)) return vec2(0.0);
  float m = min(1.0, abs(activity) / r.maxMagnitude);
  float fade = thresholdFade(r, m * r.maxMagnitude, thresholdFor(r, activity));
  return vec2(r.opacity * (weight < 0.0 ? m : weight) * fade, m);
}

// Opacity in .a, colour not yet weighted by it.
vec4 classifyActivity(float activity, float weight) {
  vec2 am = activityOpacity(runRules(), activity, weight);
  if (am.x == 0.0 && am.y == 0.0) return vec4(0.0);
  int row = uSignedMaps && activity < 0.0 ? 2 : 1;
  return vec4(colormapLookup(uColormaps, row, am.y), am.x);
}

vec4 classifyActivity(float activity) { return classifyActivity(activity, -1.0); }

float correctOpacity(float alpha, float stepRatio) {
  if (stepRatio == 1.0) return alpha;
  return 1.0 - pow(1.0 - clamp(alpha, 0.0, 1.0), stepRatio);
}

float shadeFactor(float cosine) {
  float c = abs(cosine);
  return uShadingTerms.x + uShadingTerms.y * c + uShadingTerms.z * pow(c, uShadingTerms.w);
}

// Gradient shading: central differences (±1 voxel, clamped into the lattice) taken to world
// space, then the cosine with the ray (Shading's flat-gradient rule).
float shadingAt(vec3 posVoxel, vec3 directionWorld) {
  vec3 hi = vec3(uAnatomyDims - 1);
  vec3 gVoxel;
  for (int a = 0; a < 3; ++a) {
    vec3 e = vec3(0.0);
    e[a] = 1.0;
    ivec3 i0, i1;
    vec3 f;
    corners(clamp(posVoxel + e, vec3(0.0), hi), uAnatomyDims, i0, i1, f);
    float plus = anatomyAt(i0, i1, f);
    corners(clamp(posVoxel - e, vec3(0.0), hi), uAnatomyDims, i0, i1, f);
    gVoxel[a] = 0.5 * (plus - anatomyAt(i0, i1, f));
  }
  vec3 gWorld = transpose(mat3(uAnatomyVoxelFromWorld)) * gVoxel;
  float cosine = dot(gWorld, directionWorld) / sqrt(dot(gWorld, gWorld) + uFlatEpsilon * uFlatEpsilon);
  return isnan(cosine) || isinf(cosine) ? shadeFactor(0.0) : shadeFactor(cosine);
}

// ---- Overlay layers: each sampled on its own grid, blended over what is below ----

// Map layer i's value at a world point, trilinear; 0 outside its lattice.
float overlayMapValue(int i, vec3 posWorld) {
  vec3 p = (uOverlayVoxelFromWorld[i] * vec4(posWorld, 1.0)).xyz;
  ivec3 i0, i1;
  vec3 f;
  if (!corners(p, uOverlayBox[i].xyz, i0, i1, f)) return 0.0;
  ivec3 slab = ivec3(0, 0, uOverlayBox[i].w);
  return functionalAt(uOverlays, i0 + slab, i1 + slab, f);
}

// Map layer i's rules (thresholds, signs, fade, opacity), as the run's.
ActivityRules overlayRules(int i) {
  vec4 r = uOverlayRules[i], look = uOverlayLook[i];
  return ActivityRules(r.xy, look.w > 0.5, r.z, r.w, look.x);
}

// Layer i's opacity (.a, not step-corrected) and colour at a world point (render/scene.cpp:
// classifyOverlay): a map trilinear by its rules, a label at the nearest voxel.
vec4 overlaySample(int i, vec3 posWorld) {
  vec4 look = uOverlayLook[i];
  if (look.y > 0.5) {  // labels
    vec3 p = (uOverlayVoxelFromWorld[i] * vec4(posWorld, 1.0)).xyz;
    ivec3 dims = uOverlayBox[i].xyz;
    ivec3 slab = ivec3(0, 0, uOverlayBox[i].w);
    vec3 nearest = floor(p + 0.5);
    if (any(lessThan(nearest, vec3(0.0))) || any(greaterThanEqual(nearest, vec3(dims))))
      return vec4(0.0);
    int e = int(texelFetch(uOverlays, ivec3(nearest) + slab, 0).r);
    if (e <= 0) return vec4(0.0);
    return vec4(texelFetch(uOverlayColours, ivec2(e, 2 * i), 0).rgb, look.x);
  }
  float value = overlayMapValue(i, posWorld);
  if (value == 0.0) return vec4(0.0);
  ActivityRules rules = overlayRules(i);
  vec2 am = activityOpacity(rules, value, -1.0);
  if (am.x == 0.0) return vec4(0.0);
  int row = 2 * i + (rules.signedMaps && value < 0.0 ? 1 : 0);
  return vec4(colormapLookup(uOverlayColours, row, am.y), am.x);
}

// Whether map layer i shows at posWorld (render/scene.h: overlayMapShows): show-through looks
// for its activity as for the run's; never a label layer's.
bool overlayMapShows(int i, vec3 posWorld) {
  vec4 look = uOverlayLook[i];
  if (look.y > 0.5 || !(look.x > 0.0)) return false;
  float value = overlayMapValue(i, posWorld);
  return value != 0.0 && activityShows(overlayRules(i), value);
}

// One layer's sample (opacity a, colour c) into what the layers below give (render/scene.h:
// blendLayer): over, add or the more opaque.
void blendLayer(int blend, float a, vec3 c, inout vec3 premultiplied, inout float alpha) {
  if (blend == 0) {
    premultiplied = a * c + (1.0 - a) * premultiplied;
    alpha = a + (1.0 - a) * alpha;
  } else if (blend == 1) {
    premultiplied += a * c;
    alpha += a;
  } else if (a > alpha) {
    premultiplied = a * c;
    alpha = a;
  }
}

// Each layer's part of the ray, set once a ray (marchRay).
Segment gOverlaySegments[kMaxOverlays];

// ---- Empty-space skipping: the macrocell ranges the CPU renderers use ----

// Where the ray leaves macrocell `cell` (cell c covers sample positions [c·s − 0.5, c·s + s − 0.5)
// per axis), as a world distance along it, from the sample at t and posVoxel.
float cellExit(vec3 posVoxel, vec3 dirVoxel, ivec3 cell, float cellVoxels, float t) {
  vec3 lo = vec3(cell) * cellVoxels - 0.5, hi = lo + cellVoxels;
  float tExit = kInfinity;
  for (int a = 0; a < 3; ++a)
    if (dirVoxel[a] != 0.0)
      tExit = min(tExit, t + ((dirVoxel[a] > 0.0 ? hi[a] : lo[a]) - posVoxel[a]) / dirVoxel[a]);
  return tExit;
}

// The distance along the ray (world mm from the origin) up to which nothing can show, from the
// sample at t; t itself when something may show there.
float emptyUntil(vec3 originWorld, vec3 directionWorld, float t, bool anatomyOn, bool activityOn,
                 Segment functionalSegment) {
  vec3 posWorld = originWorld + directionWorld * t;
  float until = kInfinity;
  if (anatomyOn) {
    if (!uAnatomySkip) return t;
    vec3 p = (uAnatomyVoxelFromWorld * vec4(posWorld, 1.0)).xyz;
    ivec3 c = clamp(ivec3(floor((p + 0.5) / uAnatomyCellVoxels)), ivec3(0), uAnatomyCellCount - 1);
    vec2 range = texelFetch(uAnatomyCells, c, 0).rg;
    if (range.y >= uWindow.x && range.x <= uWindow.y) return t;
    until = cellExit(p, mat3(uAnatomyVoxelFromWorld) * directionWorld, c, uAnatomyCellVoxels, t);
  }
  if (activityOn) {
    if (t < functionalSegment.tEnter) {
      until = min(until, functionalSegment.tEnter);
    } else if (t <= functionalSegment.tExit) {
      if (!uActivitySkip) return t;
      vec3 p = (uFunctionalVoxelFromWorld * vec4(posWorld, 1.0)).xyz;
      ivec3 c = clamp(ivec3(floor((p + 0.5) / uActivityCellVoxels)), ivec3(0),
                      uActivityCellCount - 1);
      vec2 range = texelFetch(uActivityCells, c, 0).rg;
      if (uBlending) {  // between two time points: the union of their ranges
        vec2 next = texelFetch(uNextActivityCells, c, 0).rg;
        range = vec2(min(range.x, next.x), max(range.y, next.y));
      }
      if (activityCanShow(range.x, range.y)) return t;
      until = min(until, cellExit(p, mat3(uFunctionalVoxelFromWorld) * directionWorld, c,
                                  uActivityCellVoxels, t));
    }
  }
  // No skipping inside an overlay's box; up to the next box ahead.
  for (int i = 0; i < uOverlayCount; ++i) {
    if (t < gOverlaySegments[i].tEnter)
      until = min(until, gOverlaySegments[i].tEnter);
    else if (t <= gOverlaySegments[i].tExit)
      return t;
  }
  return until;
}

// ---- Show-through: the first run of activity along the ray, and the veil in front ----

// The first run of samples where activity shows — the run's (with `run`) or a map layer's (x:
// its first sample, y: the one past it; −1 when none), the activity alone sampled, skipping
// what cannot hold it.
ivec2 firstActivityRun(vec3 originWorld, vec3 directionWorld, float tFirst, int samples,
                       SampleWindow clip, Segment functionalSegment, bool run) {
  int first = -1;
  for (int k = 0; k < samples; ++k) {
    float t = tFirst + float(k) * uStepMm;
    if (first < 0) {
      float until = emptyUntil(originWorld, directionWorld, t, false, run, functionalSegment);
      if (until > t) {
        k = max(k, int(min(ceil((until - tFirst) / uStepMm), float(samples))) - 1);
        continue;
      }
    }
    vec3 posWorld = originWorld + directionWorld * t;
    bool shows = false;
    if (keeps(clip, k)) {
      shows = run && activityShows(runRules(), activityAt(posWorld));
      for (int i = 0; i < uOverlayCount; ++i) shows = shows || overlayMapShows(i, posWorld);
    }
    if (shows && first < 0) first = k;
    if (!shows && first >= 0) return ivec2(first, k);
  }
  return ivec2(first, first < 0 ? -1 : samples);
}

// What of a front sample's opacity keeps the ray's opacity at most the veil (ShowThrough::keep).
float veilKeep(float alpha, float accumulated, float veil) {
  if (!(alpha > 0.0)) return 1.0;
  float allowed = accumulated >= veil ? 0.0 : (veil - accumulated) / (1.0 - accumulated);
  return alpha > allowed ? allowed / alpha : 1.0;
}

// ---- Stage 5 — composite, and the whole ray ----

Segment functionalSegmentOf(vec3 originWorld, vec3 directionWorld) {
  return segmentInBox((uFunctionalVoxelFromWorld * vec4(originWorld, 1.0)).xyz,
                      mat3(uFunctionalVoxelFromWorld) * directionWorld, uFunctionalDims);
}

vec4 marchRay(vec3 originWorld, vec3 directionWorld) {
  vec4 acc = vec4(0.0);  // associated colour, opacity
  bool anatomyOn = uMode != 1 && uHasAnatomy;
  bool activityOn = uMode != 0 && uHasFunctional && !uMaximumProjection;
  if (!anatomyOn && !activityOn && uOverlayCount == 0) return acc;
  bool functionalBox = uMode == 1;
  // No ?: between structures: WebGL forbids it.
  Segment seg;
  if (functionalBox)
    seg = functionalSegmentOf(originWorld, directionWorld);
  else
    seg = segmentInBox((uAnatomyVoxelFromWorld * vec4(originWorld, 1.0)).xyz,
                       mat3(uAnatomyVoxelFromWorld) * directionWorld, uAnatomyDims);
  if (!seg.hit) return acc;
  Segment functionalSegment = seg;
  if (activityOn) functionalSegment = functionalSegmentOf(originWorld, directionWorld);
  for (int i = 0; i < uOverlayCount; ++i) {
    // Widened by a step for rounding: the sample's own test is exact.
    Segment o = segmentInBox((uOverlayVoxelFromWorld[i] * vec4(originWorld, 1.0)).xyz,
                             mat3(uOverlayVoxelFromWorld[i]) * directionWorld, uOverlayBox[i].xyz);
    if (o.hit) {
      o.tEnter -= uStepMm;
      o.tExit += uStepMm;
    } else {
      o.tEnter = kInfinity;
      o.tExit = -kInfinity;
    }
    gOverlaySegments[i] = o;
  }
  float tFirst = seg.tEnter + 0.5 * uStepMm;
  SampleWindow clip = clipSamples(originWorld, directionWorld, tFirst);
  int samples = sampleCount(seg);
  ivec2 activeRun = ivec2(-1);
  bool mapLayers = false;  // render/scene.h: anyOverlayMap
  for (int i = 0; i < uOverlayCount; ++i)
    mapLayers = mapLayers || (uOverlayLook[i].y < 0.5 && uOverlayLook[i].x > 0.0);
  if (uShowThroughMm > 0.0 && anatomyOn && (activityOn || mapLayers))
    activeRun = firstActivityRun(originWorld, directionWorld, tFirst, samples, clip,
                                 functionalSegment, activityOn);
  float veil = -1.0;  // set at the first tissue sample in front of the activity
  for (int k = 0; k < samples; ++k) {
    if (!keeps(clip, k)) continue;
    float t = tFirst + float(k) * uStepMm;
    float until = emptyUntil(originWorld, directionWorld, t, anatomyOn, activityOn, functionalSegment);
    if (until > t) {  // on to the first sample at or past `until`
      k = max(k, int(min(ceil((until - tFirst) / uStepMm), float(samples))) - 1);
      continue;
    }
    vec3 posWorld = originWorld + directionWorld * t;
    float alpha = 0.0;
    vec3 premultiplied = vec3(0.0);
    if (anatomyOn) {
      vec3 p = (uAnatomyVoxelFromWorld * vec4(posWorld, 1.0)).xyz;
      ivec3 i0, i1;
      vec3 f;
      if (corners(p, uAnatomyDims, i0, i1, f)) {
        float value = anatomyAt(i0, i1, f);
        // NaN ("no data") fails the window test and stays transparent.
        if (value >= uWindow.x && value <= uWindow.y) {
          float t01 = uWindow.y > uWindow.x ? (value - uWindow.x) / (uWindow.y - uWindow.x) : 0.5;
          float a = uAnatomyOpacity * opacityLookup(t01);
          vec3 colour = uAnatomyRgb ? colourAt(i0, i1, f) : colormapLookup(uColormaps, 0, t01);
          if (uShading && a > 0.0) colour *= shadingAt(p, directionWorld);
          a = correctOpacity(a, uStepRatio);
          if (k < activeRun.y && a > 0.0) {
            if (veil < 0.0) {
              float depth = float(activeRun.x - k) * uStepMm;
              veil = depth <= uShowThroughMm
                         ? uVeil.x + (uVeil.y - uVeil.x) * clamp(depth / uShowThroughMm, 0.0, 1.0)
                         : 1.0;
            }
            a *= veilKeep(a, acc.a, veil);
          }
          alpha += a;
          premultiplied += a * colour;
        }
      }
    }
    if (activityOn) {
      float activity = activityAt(posWorld);
      if (activity != 0.0) {
        vec4 c = classifyActivity(activity, uHasOpacityMap ? opacityRampAt(posWorld) : -1.0);
        float a = correctOpacity(c.a, uStepRatio);
        alpha += a;
        premultiplied += a * c.rgb;
      }
    }
    for (int i = 0; i < uOverlayCount; ++i) {
      if (t < gOverlaySegments[i].tEnter || t > gOverlaySegments[i].tExit) continue;
      vec4 c = overlaySample(i, posWorld);
      if (c.a > 0.0)
        blendLayer(int(uOverlayLook[i].z), correctOpacity(c.a, uStepRatio), c.rgb, premultiplied,
                   alpha);
    }
    if (alpha <= 0.0) continue;
    float transmit = 1.0 - acc.a;
    acc.rgb += transmit * premultiplied;
    acc.a += transmit * min(alpha, 1.0);
    if (acc.a >= uTerminateAt) break;
  }
  return acc;
}

// Maximum intensity projection of the activity: the largest positive or most negative activity
// along the ray, whichever classifies more opaque; 0 when neither shows.
float maximumActivity(vec3 originWorld, vec3 directionWorld) {
  Segment seg = functionalSegmentOf(originWorld, directionWorld);
  if (!seg.hit) return 0.0;
  float tFirst = seg.tEnter + 0.5 * uStepMm;
  SampleWindow clip = clipSamples(originWorld, directionWorld, tFirst);
  float highest = 0.0, lowest = 0.0;
  int samples = sampleCount(seg);
  for (int k = 0; k < samples; ++k) {
    if (!keeps(clip, k)) continue;
    float a = activityAt(originWorld + directionWorld * (tFirst + float(k) * uStepMm));
    highest = max(highest, a);
    lowest = min(lowest, a);
  }
  float positive = classifyActivity(highest).a, negative = classifyActivity(lowest).a;
  if (positive == 0.0 && negative == 0.0) return 0.0;
  return positive >= negative ? highest : lowest;
}

void main() {
  // The ray through this pixel's centre; the CPU frame's rows run top to bottom.
  vec2 pixel = vec2(gl_FragCoord.x, uViewportSize.y - gl_FragCoord.y);
  vec2 ndc = vec2(2.0 * pixel.x / uViewportSize.x - 1.0, 1.0 - 2.0 * pixel.y / uViewportSize.y);
  vec3 directionWorld = normalize(uForwardWorld + uRightWorld * (ndc.x * uTanHalfFov.x) +
                                  uUpWorld * (ndc.y * uTanHalfFov.y));
  vec4 acc = marchRay(uEyeWorld, directionWorld);
  if (uMode != 0 && uHasFunctional && uMaximumProjection) {
    vec4 c = classifyActivity(maximumActivity(uEyeWorld, directionWorld));
    if (c.a > 0.0) {
      float a = min(c.a, 1.0);
      acc = vec4(a * c.rgb + (1.0 - a) * acc.rgb, a + (1.0 - a) * acc.a);
    }
  }
  fragColour = vec4(acc.rgb + (1.0 - acc.a) * uBackground, acc.a);
}
