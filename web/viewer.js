// Patchwork's browser viewer: the world as 3D Tiles 1.1 (see docs of `patchwork serve`), drawn
// with three.js and 3d-tiles-renderer, flown like the native patchwork-viewer.
//
// Sections:
//   1. Settings      the page's query options and the look (sky colours, light) of the native viewer
//   2. Scene         renderer, camera, sky dome, sun, fog
//   3. Tiles         TilesRenderer with implicit tiling, retries on a busy server, level bookkeeping
//   4. World extras  asset.extras.patchwork: start camera, sun, view distance, sea level
//   5. Fly controls  WASD + mouse look, up/down, speed
//   6. Figures       the overlay and window.patchworkViewer (what tests/browser reads)
//   7. Frame loop    update tiles and draw only when something changed
//
// Frames: tiles and their glTF content arrive in the tileset frame (Z up; 3d-tiles-renderer
// turns each glTF's Y up into it). Rotating tiles.group by -90° about X turns the whole tileset
// back into the world frame (metres, Y up), so the camera, sun and extras all use world
// coordinates as they are written in tileset.json. A georeferenced tileset's root transform
// puts it on the globe (Earth-centred metres); tiles.group undoes that first, so the viewer
// shows either kind the same way.

import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
import { TilesRenderer } from '3d-tiles-renderer/three';
import { ImplicitTilingPlugin } from '3d-tiles-renderer/core/plugins';

// ---------------------------------------------------------------------------------------------
// 1. Settings

const query = new URLSearchParams(window.location.search);

/** Screen-space error target [Units: pixels], as the native viewer's --pixel-error (default 2). */
const pixelError = clampNumber(Number(query.get('pixel-error') ?? 2), 0.2, 64, 2);

// Sky colours of the native viewer (src/render/renderer.cpp kHorizon, kZenith), display sRGB.
// The fog fades into the horizon colour, so the far edge of the world melts into the sky.
const HORIZON_SRGB = [0.78, 0.86, 0.93];
const ZENITH_SRGB = [0.30, 0.52, 0.85];

// Used until tileset.json says otherwise (a tileset without asset.extras.patchwork still shows).
const DEFAULT_WORLD = {
    camera: { position: [0, 300, 0], look_at: [0, 250, -5000] },
    sun_direction: [0.45, 0.80, 0.40],
    view_distance_m: 30000,
    sea_level_m: 0,
    height_max_m: 0,
    root_level: 0,
};

/** Fly speed at start [Units: m/s]: the native viewer's fly speed; Shift runs 5x faster. */
const START_SPEED_M_S = 60;
const RUN_FACTOR = 5;
const SPEED_STEP = 1.25;  // one wheel notch or one +/- press
const MOUSE_RADIANS_PER_PIXEL = 0.0025;

function clampNumber(value, lo, hi, fallback) {
    return Number.isFinite(value) ? Math.min(hi, Math.max(lo, value)) : fallback;
}

// ---------------------------------------------------------------------------------------------
// 2. Scene

const canvas = document.getElementById('view');
const figuresText = document.getElementById('figures');
const errors = [];

function reportError(message) {
    errors.push(message);
    console.error(`patchwork viewer: ${message}`);
}

const renderer = (() => {
    try {
        return new THREE.WebGLRenderer({ canvas, antialias: true });
    } catch (error) {
        figuresText.textContent = `This browser gives no WebGL 2 context: ${error.message}`;
        throw error;
    }
})();
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
renderer.setSize(window.innerWidth, window.innerHeight, false);
const horizonColour = new THREE.Color().setRGB(...HORIZON_SRGB, THREE.SRGBColorSpace);
renderer.setClearColor(horizonColour);

const scene = new THREE.Scene();
scene.fog = new THREE.Fog(horizonColour, 3000, 30000);

const camera = new THREE.PerspectiveCamera(60, window.innerWidth / window.innerHeight, 2, 31500);
camera.rotation.order = 'YXZ';  // yaw about world Y, then pitch: a fly camera never rolls

// The sky is a sphere that travels with the camera, drawn first and never writing depth, with
// the native viewer's gradient (horizon to zenith, pow 0.6) and a soft sun. Its shader writes
// display colours directly (no colour-space chunk), the same values the fog and clear colour
// show, so sky and haze meet without a seam.
const skyUniforms = {
    u_horizon: { value: new THREE.Vector3(...HORIZON_SRGB) },
    u_zenith: { value: new THREE.Vector3(...ZENITH_SRGB) },
    u_sun: { value: new THREE.Vector3(...DEFAULT_WORLD.sun_direction).normalize() },
};
const sky = new THREE.Mesh(
    new THREE.SphereGeometry(1, 32, 16),
    new THREE.ShaderMaterial({
        uniforms: skyUniforms,
        vertexShader: /* glsl */ `
            varying vec3 v_dir;
            void main() {
                v_dir = position;  // the sphere is centred on the camera and never rotated
                gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
            }`,
        fragmentShader: /* glsl */ `
            uniform vec3 u_horizon;
            uniform vec3 u_zenith;
            uniform vec3 u_sun;  // toward the sun, unit
            varying vec3 v_dir;
            void main() {
                vec3 dir = normalize(v_dir);
                float up = clamp(dir.y, 0.0, 1.0);
                vec3 c = mix(u_horizon, u_zenith, pow(up, 0.6));
                c += vec3(1.0, 0.9, 0.7) * pow(max(dot(dir, u_sun), 0.0), 200.0);
                gl_FragColor = vec4(c, 1.0);
            }`,
        side: THREE.BackSide,
        depthTest: false,
        depthWrite: false,
    }),
);
sky.renderOrder = -1;
sky.frustumCulled = false;
sky.scale.setScalar(0.5 * camera.far);  // inside the far plane at every view angle
scene.add(sky);

// Lighting after the native world shader, c * (0.40 + 0.22 * sky + 0.60 * sun), which works on
// display colours. Here the same shading happens on linear colours, so the factors are that
// curve raised to 2.2 and fitted: a strong sun over a weak sky ambient that is a little brighter
// on faces looking up. three's Lambert term divides by pi, hence the factors of pi.
const sun = new THREE.DirectionalLight(0xffffff, 1.3 * Math.PI);
const skyLight = new THREE.HemisphereLight(0xffffff, 0xb0b0b0, 0.22 * Math.PI);
scene.add(sun, sun.target, skyLight);

// ---------------------------------------------------------------------------------------------
// 3. Tiles

const tilesetUrl = new URL('tileset.json', window.location.href).toString();
const tiles = new TilesRenderer(tilesetUrl);
tiles.errorTarget = pixelError;
tiles.registerPlugin(new ImplicitTilingPlugin());
tiles.registerPlugin(new BusyServerRetryPlugin());
tiles.registerPlugin(new SingleSlashPathPlugin());
tiles.group.rotation.x = -Math.PI / 2;  // tileset frame (Z up) -> world frame (Y up)
scene.add(tiles.group);
// Tile content is meshopt-compressed (EXT_meshopt_compression) unless the server was asked for
// none: the GLTFLoader three.js ships decodes it with meshoptimizer's decoder.
const gltfLoader = new GLTFLoader(tiles.manager);
gltfLoader.setMeshoptDecoder(MeshoptDecoder);
tiles.manager.addHandler(/\.(gltf|glb)$/i, gltfLoader);
tiles.setCamera(camera);
tiles.setResolutionFromRenderer(camera, renderer);

/**
 * `patchwork serve` answers 503 with `Retry-After` when its generation queue is full: that is
 * back-pressure, not a missing tile, so the request is repeated after the server's delay
 * instead of marking the tile failed (a failed tile would stay a hole until the page reloads).
 * Any other status goes to 3d-tiles-renderer unchanged.
 */
function BusyServerRetryPlugin() {
    this.name = 'PATCHWORK_BUSY_SERVER_RETRY';
    const maxTries = 30;
    this.fetchData = async (url, options) => {
        for (let attempt = 1; ; attempt++) {
            const response = await fetch(url, options);
            if (response.status !== 503 || attempt === maxTries) return response;
            const delaySeconds = clampNumber(Number(response.headers.get('Retry-After') ?? 1), 0.1, 10, 1);
            await sleep(delaySeconds * 1000, options?.signal);
        }
    };
}

/**
 * 3d-tiles-renderer 0.5.3 joins a tile's URI to its tileset's directory as `dir + '/' + uri`, and
 * the directory of a tileset at a server's root already ends in '/': every tile of
 * `patchwork serve` would be asked for as `//tiles/...`. Collapsing repeated slashes in the
 * path gives the URLs of the layout. Registered after ImplicitTilingPlugin, so it also sees the
 * subtree URLs that plugin builds the same way.
 */
function SingleSlashPathPlugin() {
    this.name = 'PATCHWORK_SINGLE_SLASH_PATH';
    this.preprocessURL = url => {
        const parsed = new URL(url, window.location.href);
        if (parsed.protocol !== 'http:' && parsed.protocol !== 'https:') return url;
        parsed.pathname = parsed.pathname.replace(/\/{2,}/g, '/');
        return parsed.toString();
    };
}

function sleep(ms, signal) {
    return new Promise((resolve, reject) => {
        const timer = setTimeout(resolve, ms);
        signal?.addEventListener('abort', () => {
            clearTimeout(timer);
            reject(new DOMException('tile no longer needed', 'AbortError'));
        }, { once: true });
    });
}

// The world's root level K, from the extras; world level = K - implicit depth (the spec's rule).
let rootLevel = DEFAULT_WORLD.root_level;

/**
 * The world level of a tile. Implicit tiles are named by our own URL layout,
 * tiles/{content id}/{depth}/{x}/{y}.glb, which gives the depth exactly (3d-tiles-renderer's own
 * tile.internal.depth also counts the placeholder tiles its implicit-tiling plugin inserts per
 * subtree, so it is not the implicit depth). A hand-written explicit tileset falls back to its
 * depth in the tree.
 */
function worldLevelOf(tile) {
    const match = /(?:^|\/)tiles\/[^/]+\/(\d+)\/\d+\/\d+\.glb(?:$|[?#])/.exec(tile.content?.uri ?? '');
    const depth = match ? Number(match[1]) : tile.internal.depth;
    return rootLevel - depth;
}

// Tiles whose model is in memory, with their world level (kept by load/dispose events rather
// than by walking the tree each frame).
const loadedTiles = new Map();
let tilesSettled = false;  // nothing queued, downloading, parsing or being expanded
let sceneChanged = true;   // something new to draw
let tilesNeedUpdate = true;

tiles.addEventListener('load-model', ({ tile }) => {
    loadedTiles.set(tile, worldLevelOf(tile));
    sceneChanged = true;
});
tiles.addEventListener('dispose-model', ({ tile }) => {
    loadedTiles.delete(tile);
    sceneChanged = true;
});
tiles.addEventListener('tile-visibility-change', () => { sceneChanged = true; });
tiles.addEventListener('needs-update', () => { tilesNeedUpdate = true; });
tiles.addEventListener('tiles-load-start', () => { tilesSettled = false; });
tiles.addEventListener('tiles-load-end', () => { tilesSettled = true; });
tiles.addEventListener('load-error', ({ url, error }) => {
    reportError(`could not load ${url ?? 'a tile'}: ${error?.message ?? error}`);
});
tiles.addEventListener('load-root-tileset', ({ tileset }) => applyWorldExtras(tileset));

// ---------------------------------------------------------------------------------------------
// 4. World extras

let world = DEFAULT_WORLD;

function applyWorldExtras(tileset) {
    const extras = tileset?.asset?.extras?.patchwork;
    if (!extras) {
        console.warn('patchwork viewer: tileset.json has no asset.extras.patchwork; using defaults');
    }
    world = { ...DEFAULT_WORLD, ...extras };
    rootLevel = Number.isInteger(world.root_level) ? world.root_level : DEFAULT_WORLD.root_level;
    // On the globe: the root's east-north-up transform, undone (in doubles, so the tiles come
    // back to their metres exactly enough), then the turn to Y up.
    const transform = tileset?.root?.transform;
    if (Array.isArray(transform) && transform.length === 16) {
        const toWorld = new THREE.Matrix4().makeRotationX(-Math.PI / 2).multiply(new THREE.Matrix4().fromArray(transform).invert());
        tiles.group.matrixAutoUpdate = false;
        tiles.group.matrix.copy(toWorld);
        tiles.group.updateMatrixWorld(true);
    }
    // Models that arrived before the tileset's extras were read carry the default root level.
    for (const tile of loadedTiles.keys()) loadedTiles.set(tile, worldLevelOf(tile));

    const sunDirection = new THREE.Vector3(...world.sun_direction).normalize();
    skyUniforms.u_sun.value.copy(sunDirection);
    sun.position.copy(sunDirection);  // a directional light shines from its position to its target

    // The camera sees to the view distance and the haze ends there, as in the native viewer.
    const viewDistance = clampNumber(Number(world.view_distance_m), 100, 1e6, DEFAULT_WORLD.view_distance_m);
    scene.fog.near = 0.1 * viewDistance;
    scene.fog.far = viewDistance;
    camera.far = 1.05 * viewDistance;
    camera.updateProjectionMatrix();
    sky.scale.setScalar(0.5 * camera.far);

    controls.placeAt(world.camera.position, world.camera.look_at);
    sceneChanged = true;
}

/**
 * The near plane follows the camera's height over the highest ground in the world: nothing is
 * closer than that, and a point that far away sits at a view depth of at least half of it inside
 * a 60° frustum (its corners are under 60° off the axis for windows up to 2.8:1), so the plane
 * can move out to half the height without clipping anything, and the depth buffer keeps its
 * precision over the 30 km far view when flying high.
 */
function updateNearPlane() {
    const clearance = camera.position.y - Number(world.height_max_m ?? 0);
    const near = clampNumber(0.5 * clearance, 2, 200, 2);
    if (near !== camera.near) {
        camera.near = near;
        camera.updateProjectionMatrix();
    }
}

// ---------------------------------------------------------------------------------------------
// 5. Fly controls
//
// W A S D move along the view (Shift runs), Space or E rises, C or Q sinks (C as in the native
// viewer, Q as the mirror of E), the wheel or + / - scale the speed. The mouse looks around
// while the canvas holds the pointer lock (a click takes it, Esc gives it back) or while the
// right button is held, as in the native viewer.

const controls = (() => {
    const held = new Set();
    let yaw = 0;
    let pitch = 0;
    let speed = START_SPEED_M_S;
    let dragging = false;

    const look = (dx, dy) => {
        yaw -= dx * MOUSE_RADIANS_PER_PIXEL;
        pitch = Math.max(-1.55, Math.min(1.55, pitch - dy * MOUSE_RADIANS_PER_PIXEL));
        sceneChanged = tilesNeedUpdate = true;
    };
    const scaleSpeed = steps => {
        speed = Math.max(1, Math.min(50000, speed * Math.pow(SPEED_STEP, steps)));
    };

    window.addEventListener('keydown', event => {
        if (event.code === 'Equal' || event.code === 'NumpadAdd') scaleSpeed(1);
        if (event.code === 'Minus' || event.code === 'NumpadSubtract') scaleSpeed(-1);
        held.add(event.code);
    });
    window.addEventListener('keyup', event => held.delete(event.code));
    window.addEventListener('blur', () => held.clear());  // keys released while away stay held otherwise

    canvas.addEventListener('click', () => {
        if (document.pointerLockElement !== canvas) canvas.requestPointerLock?.()?.catch?.(() => {});
    });
    canvas.addEventListener('contextmenu', event => event.preventDefault());
    canvas.addEventListener('mousedown', event => { if (event.button === 2) dragging = true; });
    window.addEventListener('mouseup', event => { if (event.button === 2) dragging = false; });
    window.addEventListener('mousemove', event => {
        if (document.pointerLockElement === canvas || dragging) look(event.movementX, event.movementY);
    });
    canvas.addEventListener('wheel', event => {
        event.preventDefault();
        scaleSpeed(event.deltaY < 0 ? 1 : -1);
    }, { passive: false });

    const forward = new THREE.Vector3();
    const right = new THREE.Vector3();
    const step = new THREE.Vector3();

    return {
        get speed() { return speed; },

        placeAt(position, lookAt) {
            camera.position.fromArray(position);
            const direction = new THREE.Vector3().fromArray(lookAt).sub(camera.position).normalize();
            yaw = Math.atan2(-direction.x, -direction.z);
            pitch = Math.asin(Math.max(-1, Math.min(1, direction.y)));
            camera.rotation.set(pitch, yaw, 0);
            camera.updateMatrixWorld();
            sceneChanged = tilesNeedUpdate = true;
        },

        /** Moves the camera for dt seconds of held keys; true when it moved or turned. */
        update(dt) {
            const turned = camera.rotation.x !== pitch || camera.rotation.y !== yaw;
            camera.rotation.set(pitch, yaw, 0);
            camera.getWorldDirection(forward);
            right.crossVectors(forward, camera.up).normalize();
            step.set(0, 0, 0);
            if (held.has('KeyW')) step.add(forward);
            if (held.has('KeyS')) step.sub(forward);
            if (held.has('KeyD')) step.add(right);
            if (held.has('KeyA')) step.sub(right);
            if (held.has('Space') || held.has('KeyE')) step.y += 1;
            if (held.has('KeyC') || held.has('KeyQ')) step.y -= 1;
            const running = held.has('ShiftLeft') || held.has('ShiftRight');
            const moved = step.lengthSq() > 0;
            if (moved) camera.position.addScaledVector(step.normalize(), speed * (running ? RUN_FACTOR : 1) * dt);
            return moved || turned;
        },
    };
})();

controls.placeAt(DEFAULT_WORLD.camera.position, DEFAULT_WORLD.camera.look_at);

// ---------------------------------------------------------------------------------------------
// 6. Figures

let firstFarViewMs = null;  // page start to the first full far view (see noteFarView)
let framesDrawn = 0;
let fps = 0;
let fpsWindowStart = performance.now();
let lastFiguresUpdate = 0;

function visibleContentTiles() {
    return [...tiles.visibleTiles].filter(tile => tile.internal.hasRenderableContent);
}

function distinctSorted(levels) {
    return [...new Set(levels)].sort((a, b) => a - b);
}

function stats() {
    const visible = visibleContentTiles();
    return {
        tilesLoaded: loadedTiles.size,
        tilesVisible: visible.length,
        levelsVisible: distinctSorted(visible.map(worldLevelOf)),
        levelsLoaded: distinctSorted([...loadedTiles.values()]),
        errors: [...errors],
        firstFarViewMs,
        settled: tilesSettled,
        fps,
        camera: camera.position.toArray(),
    };
}

/**
 * The far view is up when 3d-tiles-renderer has nothing queued, downloading, parsing or still
 * to expand (its tiles-load-end) and it shows tiles. performance.now() counts from navigation
 * start, so the figure includes loading this page and its scripts.
 */
function noteFarView() {
    if (firstFarViewMs === null && tilesSettled && visibleContentTiles().length > 0) {
        firstFarViewMs = Math.round(performance.now());
        console.info(`patchwork viewer: far view up after ${firstFarViewMs} ms`);
    }
}

function updateFigures(now) {
    if (now - lastFiguresUpdate < 250) return;
    lastFiguresUpdate = now;
    const visible = visibleContentTiles();
    const perLevel = new Map();
    for (const tile of visible) {
        const level = worldLevelOf(tile);
        perLevel.set(level, (perLevel.get(level) ?? 0) + 1);
    }
    const levelList = [...perLevel].sort((a, b) => a[0] - b[0]).map(([l, n]) => `L${l}:${n}`).join(' ');
    const p = camera.position;
    const seaLevel = Number(world.sea_level_m ?? 0);
    figuresText.textContent = [
        `tiles loaded ${loadedTiles.size}, visible ${visible.length}${tilesSettled ? '' : ' (loading)'}`,
        `levels visible ${levelList || '–'}`,
        // Frames are drawn only when something changes, so a still view reads "idle", not 0 fps.
        `${fps > 0 ? `${fps.toFixed(0)} fps` : 'idle'} · speed ${controls.speed.toFixed(0)} m/s`,
        `camera ${p.x.toFixed(0)}, ${p.y.toFixed(0)}, ${p.z.toFixed(0)} m (${(p.y - seaLevel).toFixed(0)} m above sea)`,
        firstFarViewMs === null ? 'far view: loading' : `far view in ${(firstFarViewMs / 1000).toFixed(1)} s`,
        ...errors.slice(-3).map(message => `error: ${message}`),
    ].join('\n');
}

// What tests/browser/browser_check.mjs reads; also handy from the devtools console.
window.patchworkViewer = {
    stats,
    /** The sky's colours as 0..255 sRGB, for checking a screenshot. */
    skyColours: () => ({
        horizon: HORIZON_SRGB.map(c => Math.round(c * 255)),
        zenith: ZENITH_SRGB.map(c => Math.round(c * 255)),
    }),
    camera,
    tiles,
    controls,
};

// ---------------------------------------------------------------------------------------------
// 7. Frame loop
//
// Each animation frame moves the camera; tiles.update() runs only when the camera moved or
// 3d-tiles-renderer asked for it (a load finished), and the scene is drawn only when the view
// or the drawn tiles changed. An idle viewer thus costs nothing, and on a software renderer the
// CPU goes to parsing tiles instead of repainting the same picture.

window.addEventListener('resize', () => {
    renderer.setSize(window.innerWidth, window.innerHeight, false);
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    tiles.setResolutionFromRenderer(camera, renderer);
    sceneChanged = tilesNeedUpdate = true;
});

let lastFrame = performance.now();
let lastDraw = -Infinity;

function frame(now) {
    requestAnimationFrame(frame);
    const dt = Math.min(0.25, (now - lastFrame) / 1000);  // a stalled tab does not teleport
    lastFrame = now;

    if (controls.update(dt)) sceneChanged = tilesNeedUpdate = true;
    if (tilesNeedUpdate || !tilesSettled) {
        tilesNeedUpdate = false;
        updateNearPlane();
        camera.updateMatrixWorld();
        sky.position.copy(camera.position);
        tiles.update();
    }
    // While tiles stream in, a frame is drawn at most every 250 ms: on a software renderer a
    // frame can take longer than the parsing it would hold up, and the far view then takes
    // several times as long to arrive. Once loading settles every change is drawn at once.
    const drawDue = tilesSettled || now - lastDraw >= 250;
    if (sceneChanged && drawDue) {
        sceneChanged = false;
        lastDraw = now;
        sky.position.copy(camera.position);
        renderer.render(scene, camera);
        framesDrawn++;
    }
    noteFarView();

    if (now - fpsWindowStart >= 1000) {
        fps = (framesDrawn * 1000) / (now - fpsWindowStart);
        framesDrawn = 0;
        fpsWindowStart = now;
    }
    updateFigures(now);
}

requestAnimationFrame(frame);
