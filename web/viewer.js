// Patchwork's browser viewer: the world as 3D Tiles 1.1 (see docs of `patchwork serve`), drawn
// with three.js and 3d-tiles-renderer, flown and walked like the native patchwork-viewer.
//
// Sections:
//   1. Settings      the page's query options and the look (sky colours, light) of the native viewer
//   2. Scene         renderer, camera, sky dome, sun, fog
//   3. Tiles         TilesRenderer with implicit tiling, retries on a busy server, level bookkeeping,
//                    the ground under the camera (ground.js)
//   4. World extras  asset.extras.patchwork: start camera, sun, view distance, sea level
//   5. Controls      fly and walk: WASD + mouse look, touch, the ground holding the eye
//   6. View modes    final colours, or tiles coloured by level
//   7. View link     the camera in the URL's fragment (view_link.js)
//   8. Figures       the overlay and window.patchworkViewer (what tests/browser reads)
//   9. Frame loop    update tiles and draw only when something changed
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
import { Ground, implicitTileOf } from './ground.js';
import { MAX_PITCH_DEG, formatViewLink, parseViewLink } from './view_link.js';

// ---------------------------------------------------------------------------------------------
// 1. Settings

const query = new URLSearchParams(window.location.search);

/** Screen-space error target [Units: pixels], as the native viewer's --pixel-error (default 2). */
const pixelError = clampNumber(Number(query.get('pixel-error') ?? 2), 0.2, 64, 2);
/** ?ground=off: the camera flies free, through the ground (to measure what the ground costs). */
const groundHolds = query.get('ground') !== 'off';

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
/** Walking speed [Units: m/s], as the native viewer's. */
const WALK_SPEED_M_S = 6;
const RUN_FACTOR = 5;
const SPEED_STEP = 1.25;  // one wheel notch or one +/- press
const MOUSE_RADIANS_PER_PIXEL = 0.0025;
const TOUCH_RADIANS_PER_PIXEL = 0.005;
/** A two-finger spread of this many pixels moves one second's travel [Units: pixels]. */
const PINCH_PIXELS_PER_SECOND = 200;

// The ground holds the eye as in the native viewer (src/viewer/camera.hpp): flying, at least
// FLY_CLEARANCE_M above the ground; walking, WALK_EYE_M over it [Units: metres].
const FLY_CLEARANCE_M = 2;
const WALK_EYE_M = 1.7;
// Walking, the eye's height follows the ground averaged over a footprint (the eye's point and
// four points this far around it), with this time constant: smooth over the mesh's facet edges.
const WALK_FOOTPRINT_M = 0.75;
const WALK_SMOOTHING_S = 0.08;
// Moving, the ground is also asked for where the eye will be this far ahead [Units: seconds],
// so that its tiles arrive before the eye does.
const LOOK_AHEAD_S = [0.4, 0.8, 1.6];

// The native viewer's colours by level (src/render/renderer.cpp), display sRGB, level mod 6.
const LEVEL_COLOURS_SRGB = [[0.90, 0.30, 0.25], [0.95, 0.70, 0.20], [0.45, 0.80, 0.30],
                            [0.25, 0.70, 0.85], [0.35, 0.40, 0.90], [0.80, 0.40, 0.85]];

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
 * Any other status goes to the caller unchanged.
 */
async function fetchWithRetry(url, options) {
    const maxTries = 30;
    for (let attempt = 1; ; attempt++) {
        const response = await fetch(url, options);
        if (response.status !== 503 || attempt === maxTries) return response;
        const delaySeconds = clampNumber(Number(response.headers.get('Retry-After') ?? 1), 0.1, 10, 1);
        await sleep(delaySeconds * 1000, options?.signal);
    }
}

/** fetchWithRetry for 3d-tiles-renderer's own downloads. */
function BusyServerRetryPlugin() {
    this.name = 'PATCHWORK_BUSY_SERVER_RETRY';
    this.fetchData = fetchWithRetry;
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
    return rootLevel - (implicitTileOf(tile.content?.uri)?.depth ?? tile.internal.depth);
}

// Tiles whose model is in memory, with their world level and scene (kept by load/dispose events
// rather than by walking the tree each frame).
const loadedTiles = new Map();
const ground = new Ground({ fetchData: fetchWithRetry, gltfLoader, onError: reportError });
let tilesSettled = false;  // nothing queued, downloading, parsing or being expanded
let sceneChanged = true;   // something new to draw
let tilesNeedUpdate = true;

tiles.addEventListener('load-model', ({ tile, scene }) => {
    const level = worldLevelOf(tile);
    loadedTiles.set(tile, { level, scene });
    ground.addLoaded(tile, scene);
    paintTile(scene, level);
    sceneChanged = true;
});
tiles.addEventListener('dispose-model', ({ tile }) => {
    loadedTiles.delete(tile);
    ground.removeLoaded(tile);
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
    for (const [tile, loaded] of loadedTiles) loaded.level = worldLevelOf(tile);
    ground.setWorld(world, tileset?.root, tilesetUrl);
    for (const [tile, { scene }] of loadedTiles) ground.addLoaded(tile, scene);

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
    // A link's view goes over the tileset's start camera.
    viewLink.applyFromUrl();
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
// 5. Controls
//
// Fly (the start): W A S D move along the view (Shift runs), Space or E rises, C or Q sinks (C
// as in the native viewer, Q as the mirror of E), the wheel or + / - scale the speed. Walk (F,
// as natively, or the walk button): W A S D along the ground at walking pace, the look free,
// the eye 1.7 m over the ground. The mouse looks around while the canvas holds the pointer lock
// (a click takes it, Esc gives it back) or while the right button is held. Touch: one finger
// looks, two fingers move (spread them to go forward, pinch to go back).
//
// The ground (ground.js) holds the eye in both modes, over land or water, at any speed. Where
// the ground under the next position is not known yet, the camera waits (it may still look
// around) rather than guess: that lasts the moment the ground's tile takes to arrive.

const controls = (() => {
    const held = new Set();
    const touches = new Map();  // pointerId -> last position, touch pointers only
    let yaw = 0;
    let pitch = 0;
    let speed = START_SPEED_M_S;
    let dragging = false;
    let walking = false;
    let pinchMetres = 0;        // asked for by two fingers, not moved yet
    let groundState = 'free';   // free (high above it), held, waiting, none (no ground here)
    let lastGround = null;
    let waits = 0;              // frames the camera waited for the ground
    const track = [];           // the eye frame by frame, for tests/browser (the last TRACK_FRAMES)
    const TRACK_FRAMES = 4000;

    const look = (dx, dy, radiansPerPixel = MOUSE_RADIANS_PER_PIXEL) => {
        yaw -= dx * radiansPerPixel;
        const limit = (MAX_PITCH_DEG * Math.PI) / 180;
        pitch = Math.max(-limit, Math.min(limit, pitch - dy * radiansPerPixel));
        sceneChanged = tilesNeedUpdate = true;
    };
    const scaleSpeed = steps => {
        speed = Math.max(1, Math.min(50000, speed * Math.pow(SPEED_STEP, steps)));
    };
    const travelSpeed = running => (walking ? WALK_SPEED_M_S : speed) * (running ? RUN_FACTOR : 1);

    window.addEventListener('keydown', event => {
        if (event.code === 'Equal' || event.code === 'NumpadAdd') scaleSpeed(1);
        if (event.code === 'Minus' || event.code === 'NumpadSubtract') scaleSpeed(-1);
        if (!event.repeat && event.code === 'KeyF') setWalking(!walking);
        if (!event.repeat && event.code === 'Digit1') setViewMode('final');
        if (!event.repeat && event.code === 'Digit5') setViewMode(viewMode === 'levels' ? 'final' : 'levels');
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

    // Touch, through pointer events (the canvas's touch-action is none: no page scroll or zoom).
    const spread = () => {
        const [a, b] = [...touches.values()];
        return Math.hypot(a.x - b.x, a.y - b.y);
    };
    canvas.addEventListener('pointerdown', event => {
        if (event.pointerType !== 'touch') return;
        touches.set(event.pointerId, { x: event.clientX, y: event.clientY });
        canvas.setPointerCapture?.(event.pointerId);
    });
    canvas.addEventListener('pointermove', event => {
        const last = touches.get(event.pointerId);
        if (!last) return;
        const before = touches.size === 2 ? spread() : 0;
        const dx = event.clientX - last.x;
        const dy = event.clientY - last.y;
        touches.set(event.pointerId, { x: event.clientX, y: event.clientY });
        if (touches.size === 1) look(dx, dy, TOUCH_RADIANS_PER_PIXEL);
        else if (touches.size === 2) pinchMetres += ((spread() - before) / PINCH_PIXELS_PER_SECOND) * travelSpeed(false);
    });
    const lift = event => touches.delete(event.pointerId);
    canvas.addEventListener('pointerup', lift);
    canvas.addEventListener('pointercancel', lift);

    function setWalking(on) {
        walking = on;
        walkButton.setAttribute('aria-pressed', String(on));
        sceneChanged = tilesNeedUpdate = true;
    }
    const walkButton = document.getElementById('walk-button');
    walkButton.addEventListener('click', () => setWalking(!walking));

    const forward = new THREE.Vector3();
    const along = new THREE.Vector3();
    const right = new THREE.Vector3();
    const step = new THREE.Vector3();
    const next = new THREE.Vector3();
    const velocity = new THREE.Vector3();

    // The walking eye's ground: the mean over the footprint of the points whose ground is known.
    function footprintGround(x, z, centre) {
        let sum = centre;
        let n = 1;
        for (const [ox, oz] of [[1, 0], [-1, 0], [0, 1], [0, -1]]) {
            const g = ground.heightAt(x + ox * WALK_FOOTPRINT_M, z + oz * WALK_FOOTPRINT_M);
            if (g && g.height > -Infinity) sum += g.height, n++;
        }
        return sum / n;
    }

    // Puts the eye at `next` as the ground allows; false (stay) while the ground there is not
    // known, unless the move is straight up.
    function holdOverGround(dt) {
        if (!groundHolds || (!walking && !ground.mayBeAbove(next.y - FLY_CLEARANCE_M))) {
            groundState = 'free';
            return true;
        }
        const g = ground.heightAt(next.x, next.z, next.y);
        lastGround = g;
        if (g === null) {
            groundState = 'waiting';
            // Straight up cannot meet the ground: that much is allowed while waiting.
            return next.x === camera.position.x && next.z === camera.position.z && next.y > camera.position.y;
        }
        if (g.height === -Infinity) {
            groundState = 'none';
            if (walking) next.y = camera.position.y;
            return true;
        }
        groundState = 'held';
        if (!walking) {
            // A coarse tile lies within its geometric error of the surface: stay clear of that too.
            next.y = Math.max(next.y, g.height + g.margin + FLY_CLEARANCE_M);
            return true;
        }
        const target = footprintGround(next.x, next.z, g.height) + WALK_EYE_M;
        const follow = 1 - Math.exp(-dt / WALK_SMOOTHING_S);
        next.y = camera.position.y + (target - camera.position.y) * follow;
        next.y = Math.max(next.y, g.height + 0.5 * WALK_EYE_M);  // never into the ground, however fast
        return true;
    }

    return {
        get speed() { return travelSpeed(false); },
        get walking() { return walking; },
        get groundState() { return groundState; },
        get groundWaits() { return waits; },
        /** The eye over the ground last found under it [Units: metres], or null. */
        get clearance() {
            return lastGround && lastGround.height > -Infinity ? camera.position.y - lastGround.height : null;
        },
        /** The eye, frame by frame it moved: { t (ms), x, y, z, walking } for the last frames. */
        track: () => track.slice(),

        placeAt(position, lookAt) {
            camera.position.fromArray(position);
            const direction = new THREE.Vector3().fromArray(lookAt).sub(camera.position).normalize();
            yaw = Math.atan2(-direction.x, -direction.z);
            pitch = Math.asin(Math.max(-1, Math.min(1, direction.y)));
            camera.rotation.set(pitch, yaw, 0);
            camera.updateMatrixWorld();
            sceneChanged = tilesNeedUpdate = true;
        },

        /** The camera as a link's view (view_link.js). */
        view() {
            return {
                position: camera.position.toArray(),
                headingDeg: (-yaw * 180) / Math.PI,
                pitchDeg: (pitch * 180) / Math.PI,
                mode: walking ? 'walk' : 'fly',
            };
        },
        setView({ position, headingDeg, pitchDeg, mode }) {
            camera.position.fromArray(position);
            yaw = (-headingDeg * Math.PI) / 180;
            pitch = (pitchDeg * Math.PI) / 180;
            camera.rotation.set(pitch, yaw, 0);
            camera.updateMatrixWorld();
            setWalking(mode === 'walk');
        },

        /** Moves the camera for dt seconds of held keys and touches; true when it moved or turned. */
        update(dt, now) {
            const turned = camera.rotation.x !== pitch || camera.rotation.y !== yaw;
            camera.rotation.set(pitch, yaw, 0);
            camera.getWorldDirection(forward);
            // Walking goes along the ground whatever the pitch; flying along the view.
            if (walking) along.set(forward.x, 0, forward.z).normalize();
            else along.copy(forward);
            right.crossVectors(along, camera.up).normalize();
            step.set(0, 0, 0);
            if (held.has('KeyW')) step.add(along);
            if (held.has('KeyS')) step.sub(along);
            if (held.has('KeyD')) step.add(right);
            if (held.has('KeyA')) step.sub(right);
            if (!walking && (held.has('Space') || held.has('KeyE'))) step.y += 1;
            if (!walking && (held.has('KeyC') || held.has('KeyQ'))) step.y -= 1;
            const running = held.has('ShiftLeft') || held.has('ShiftRight');
            next.copy(camera.position);
            if (step.lengthSq() > 0) next.addScaledVector(step.normalize(), travelSpeed(running) * dt);
            next.addScaledVector(along, pinchMetres);
            if (!holdOverGround(dt)) {
                waits++;  // the pinch's metres wait with the camera
                return turned;
            }
            pinchMetres = 0;
            velocity.subVectors(next, camera.position).divideScalar(Math.max(dt, 1e-3));
            const moved = !next.equals(camera.position);
            camera.position.copy(next);
            if (moved && groundHolds && groundState !== 'free') {
                for (const s of LOOK_AHEAD_S) ground.heightAt(next.x + velocity.x * s, next.z + velocity.z * s, next.y);
            }
            if (moved) {
                track.push({ t: now, x: next.x, y: next.y, z: next.z, walking });
                if (track.length > TRACK_FRAMES) track.splice(0, track.length - TRACK_FRAMES);
            }
            return moved || turned;
        },
    };
})();

controls.placeAt(DEFAULT_WORLD.camera.position, DEFAULT_WORLD.camera.look_at);

// ---------------------------------------------------------------------------------------------
// 6. View modes
//
// Final colours (1), or each tile's terrain in its level's colour (5, or the levels button), as
// the native viewer's view modes 1 and 5; water, trees and sheep keep their colours.

let viewMode = 'final';
const levelMaterials = LEVEL_COLOURS_SRGB.map(c => new THREE.MeshLambertMaterial({
    color: new THREE.Color().setRGB(...c, THREE.SRGBColorSpace),
    flatShading: true,
}));
const levelsButton = document.getElementById('levels-button');
levelsButton.addEventListener('click', () => setViewMode(viewMode === 'levels' ? 'final' : 'levels'));

function paintTile(scene, level) {
    scene.traverse(object => {
        if (!object.isMesh || object.name !== 'terrain') return;
        object.userData.finalMaterial ??= object.material;
        object.material = viewMode === 'levels' ? levelMaterials[((level % 6) + 6) % 6] : object.userData.finalMaterial;
    });
}

function setViewMode(mode) {
    viewMode = mode;
    levelsButton.setAttribute('aria-pressed', String(mode === 'levels'));
    for (const { scene, level } of loadedTiles.values()) paintTile(scene, level);
    sceneChanged = true;
}

// ---------------------------------------------------------------------------------------------
// 7. View link
//
// The fragment follows the camera (at most every half second, replacing the history entry, so
// the back button is not flooded), once the page's own view is set: a link is applied after the
// tileset's start camera, and again when the fragment is edited. A malformed one is ignored
// with a line in the overlay; the default view stays.

const viewLink = (() => {
    let ready = false;
    let message = '';
    let written = location.hash.replace(/^#/, '');  // the fragment as this page last left it
    let synced = '';                                // the camera's view when it was written (or applied)
    let lastWrite = 0;

    function applyFromUrl() {
        ready = true;
        const parsed = parseViewLink(location.hash);
        message = '';
        written = location.hash.replace(/^#/, '');
        if (parsed?.error) {
            message = `link ignored: ${parsed.error}`;
            console.warn(`patchwork viewer: ${message}`);
        } else if (parsed) {
            controls.setView(parsed.view);
            sceneChanged = tilesNeedUpdate = true;
        }
        // The fragment stays as it was (a malformed one too) until the camera moves.
        synced = formatViewLink(controls.view());
    }
    window.addEventListener('hashchange', () => {
        if (location.hash.replace(/^#/, '') !== written) applyFromUrl();
    });

    return {
        applyFromUrl,
        get message() { return message; },
        /** Writes the camera into the fragment when it moved (called every frame). */
        update(now) {
            if (!ready || now - lastWrite < 500) return;
            const fragment = formatViewLink(controls.view());
            if (fragment === synced) return;
            lastWrite = now;
            synced = written = fragment;
            message = '';
            history.replaceState(history.state, '', `#${fragment}`);
        },
    };
})();

// ---------------------------------------------------------------------------------------------
// 8. Figures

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
        levelsLoaded: distinctSorted([...loadedTiles.values()].map(t => t.level)),
        errors: [...errors],
        firstFarViewMs,
        settled: tilesSettled,
        fps,
        camera: camera.position.toArray(),
        view: controls.view(),
        walking: controls.walking,
        ground: controls.groundState,
        groundWaits: controls.groundWaits,
        clearanceM: controls.clearance,
        viewMode,
        linkMessage: viewLink.message,
        groundTiles: ground.figures(),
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
    const clearance = controls.clearance;
    const over = {
        free: '',
        held: clearance === null ? '' : ` · ${clearance.toFixed(1)} m over the ground`,
        waiting: ' · waiting for the ground',
        none: ' · no ground here',
    }[controls.groundState];
    figuresText.textContent = [
        `tiles loaded ${loadedTiles.size}, visible ${visible.length}${tilesSettled ? '' : ' (loading)'}`,
        `levels visible ${levelList || '–'}${viewMode === 'levels' ? ' (coloured by level)' : ''}`,
        // Frames are drawn only when something changes, so a still view reads "idle", not 0 fps.
        `${fps > 0 ? `${fps.toFixed(0)} fps` : 'idle'} · ${controls.walking ? 'walk' : 'fly'} ${controls.speed.toFixed(0)} m/s${over}`,
        `camera ${p.x.toFixed(0)}, ${p.y.toFixed(0)}, ${p.z.toFixed(0)} m (${(p.y - seaLevel).toFixed(0)} m above sea)`,
        firstFarViewMs === null ? 'far view: loading' : `far view in ${(firstFarViewMs / 1000).toFixed(1)} s`,
        ...(viewLink.message ? [viewLink.message] : []),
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
    setViewMode,
    /** Each loaded tile's level and its terrain's colour as drawn (sRGB hex, '' for vertex colours). */
    terrainColours: () => [...loadedTiles.values()].flatMap(({ level, scene }) => {
        const found = [];
        scene.traverse(object => {
            if (object.isMesh && object.name === 'terrain') {
                found.push({ level, colour: object.material.vertexColors ? '' : object.material.color.getHexString(THREE.SRGBColorSpace) });
            }
        });
        return found;
    }),
    levelColours: () => LEVEL_COLOURS_SRGB.map(c => new THREE.Color().setRGB(...c, THREE.SRGBColorSpace).getHexString(THREE.SRGBColorSpace)),
};

// ---------------------------------------------------------------------------------------------
// 9. Frame loop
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

    if (controls.update(dt, now)) sceneChanged = tilesNeedUpdate = true;
    viewLink.update(now);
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
