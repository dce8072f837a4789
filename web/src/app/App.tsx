/**
 * Mimic's live page: source bar, preview with overlay, the two characters, and the side panels.
 * Per-frame work lives in LiveSession; this component holds low-rate state only.
 */
import { useCallback, useEffect, useMemo, useRef, useState } from 'react';
import { CUTOUT_CHARACTERS, createCutoutCharacter } from '../characters/cutout';
import { MESH_CHARACTERS, createMeshCharacter } from '../characters/mesh';
import type { Character, CutoutCharacter, SwapSlotInfo } from '../characters/types';
import { CaptureError, listCameras, type CameraInfo } from '../capture/camera';
import { cameraSource, sourceForFile } from '../capture/frameSource';
import { ExpressionsPanel } from '../ui/ExpressionsPanel';
import { CanonicalPanel, type CanonicalPanelHandle } from '../ui/CanonicalPanel';
import { BlendshapePanel, type BlendshapePanelHandle } from '../ui/BlendshapePanel';
import { CharacterView } from '../ui/CharacterView';
import { SettingsPanel } from '../ui/SettingsPanel';
import { StatsPanel } from '../ui/StatsPanel';
import { IdentityPanel } from '../ui/IdentityPanel';
import { FaceModelDemos } from '../ui/FaceModelDemos';
import { FaceDataPanel } from '../ui/FaceDataPanel';
import { TakesPanel } from '../ui/takes/TakesPanel';
import { ReviewGrid } from '../ui/characterReview/ReviewGrid';
import { stylisedRig } from '../characters/mesh/stylised/rigs';
import { pageStatus } from '../ui/status';
import { loadSettings, parseResolution, saveSettings, type Settings } from '../state/settings';
import { LiveSession } from './liveSession';
import type { SessionSnapshot } from '../session/port';
import { installDiagnostics } from './diagnostics';
import { isTypingTarget } from '../ui/keyboard';
import { RetargetPicker, nextRetargetMode } from '../ui/RetargetPicker';
import { RETARGET_CHARACTERS } from '../models/manifest';
import type { RetargetMode } from '../rig/retarget';

/** Whether a mesh character has a retarget pack (seed 001's stylised characters). */
const retargetable = (id: string) => (RETARGET_CHARACTERS as readonly string[]).includes(id);

export function App() {
  const [settings, setSettings] = useState<Settings>(() => {
    const s = loadSettings();
    return {
      ...s,
      cutoutId: CUTOUT_CHARACTERS.some((c) => c.id === s.cutoutId) ? s.cutoutId : CUTOUT_CHARACTERS[0].id,
      meshId: MESH_CHARACTERS.some((c) => c.id === s.meshId) ? s.meshId : MESH_CHARACTERS[0].id,
    };
  });
  const [snapshot, setSnapshot] = useState<SessionSnapshot | null>(null);
  const [captureError, setCaptureError] = useState<CaptureError | null>(null);
  const [cameras, setCameras] = useState<CameraInfo[]>([]);
  const [notice, setNotice] = useState<string | null>(null);
  const [dragging, setDragging] = useState(false);
  const [cutoutSlots, setCutoutSlots] = useState<readonly SwapSlotInfo[] | null>(null);
  // The stylised character whose expression database is being reviewed (a dialog over the page).
  const [reviewing, setReviewing] = useState<string | null>(null);
  // The semantic face's panels mount when opened: the model (onnxruntime in a worker) loads only when wanted.
  const [faceOpen, setFaceOpen] = useState({ identity: false, demos: false, data: false });
  const session = useMemo(() => new LiveSession(), []);
  const preview = useRef<HTMLDivElement>(null);
  const overlay = useRef<HTMLCanvasElement>(null);
  const fileInput = useRef<HTMLInputElement>(null);
  const bsPanel = useRef<BlendshapePanelHandle>(null);
  const canonicalPanel = useRef<CanonicalPanelHandle>(null);
  const characters = useRef<{ cutout: Character | null; mesh: Character | null }>({ cutout: null, mesh: null });
  const delegateRef = useRef(settings.delegate);
  const maxFacesRef = useRef(settings.maxFaces);
  const canonicalRef = useRef(settings.canonicalModel);

  // Session lifetime = page lifetime.
  useEffect(() => {
    session.onSnapshot = setSnapshot;
    session.onFrame = (r) => {
      bsPanel.current?.update(r.blendshapes);
      canonicalPanel.current?.update(r.timestampMs, r.canonical);
    };
    session.setOverlayCanvas(overlay.current);
    session.applySettings(settings);
    session.init(settings).catch(() => {
      // Reported through the snapshot's tracker status.
    });
    const uninstall = installDiagnostics(session);
    // A performer who used the camera last time gets it back without a click.
    if (settings.autoStartCamera) void startCamera();
    void listCameras().then(setCameras).catch(() => setCameras([]));
    return () => {
      uninstall();
      session.dispose();
    };
    // eslint-disable-next-line react-hooks/exhaustive-deps
  }, [session]);

  // Settings: persist, apply live; the delegate and face count need a landmarker rebuild.
  useEffect(() => {
    saveSettings(settings);
    session.applySettings(settings);
    if (settings.canonicalModel !== canonicalRef.current) {
      canonicalRef.current = settings.canonicalModel;
      session.setCanonical(settings);
    }
    if (settings.delegate !== delegateRef.current || settings.maxFaces !== maxFacesRef.current) {
      delegateRef.current = settings.delegate;
      maxFacesRef.current = settings.maxFaces;
      session.init(settings).catch(() => {});
    }
  }, [settings, session]);

  // Perceptual retargeting follows the mesh character and its mode (the worker loads its pack once).
  const retargetMode: RetargetMode = settings.retargetModes[settings.meshId] ?? 'geometric';
  useEffect(() => {
    session.setRetarget(retargetable(settings.meshId) ? settings.meshId : null, retargetMode);
  }, [session, settings.meshId, retargetMode]);
  const setRetargetMode = useCallback((mode: RetargetMode) => {
    setSettings((s) => ({ ...s, retargetModes: { ...s.retargetModes, [s.meshId]: mode } }));
  }, []);

  const updateCharacters = useCallback(() => {
    session.setCharacters([characters.current.cutout, characters.current.mesh].filter((c): c is Character => c !== null));
  }, [session]);
  const onCutout = useCallback((c: Character | null) => {
    characters.current.cutout = c;
    setCutoutSlots(c && c.kind === 'cutout' ? (c as CutoutCharacter).slots : null);
    updateCharacters();
  }, [updateCharacters]);
  const onMesh = useCallback((c: Character | null) => {
    characters.current.mesh = c;
    updateCharacters();
  }, [updateCharacters]);

  const showSourceElement = (el: HTMLVideoElement | HTMLImageElement) => {
    const host = preview.current;
    if (!host) return;
    host.querySelectorAll('video, img').forEach((n) => n.remove());
    el.classList.add('preview-media');
    el.setAttribute('data-testid', 'preview-media');
    host.prepend(el);
  };

  const startCamera = async (deviceId: string | null = settings.cameraId, resolution: string = settings.resolution) => {
    setCaptureError(null);
    try {
      const src = await cameraSource(deviceId, parseResolution(resolution));
      showSourceElement(src.element);
      session.setSource(src);
      setSettings((s) => (s.autoStartCamera ? s : { ...s, autoStartCamera: true }));
      setCameras(await listCameras());
    } catch (err) {
      session.setSource(null);
      setSettings((s) => ({ ...s, autoStartCamera: false }));
      setCaptureError(err instanceof CaptureError ? err : new CaptureError('other', String(err)));
    }
  };

  const stopSource = () => {
    session.setSource(null);
    preview.current?.querySelectorAll('video, img').forEach((n) => n.remove());
    setSettings((s) => ({ ...s, autoStartCamera: false }));
  };

  const openFile = async (file: File) => {
    setCaptureError(null);
    try {
      const src = await sourceForFile(file);
      showSourceElement(src.element);
      session.setSource(src);
    } catch (err) {
      setCaptureError(err instanceof CaptureError ? err : new CaptureError('unreadable-file', String(err)));
    }
  };

  const setRest = async () => {
    const r = await session.setRest();
    setNotice(r.message);
  };
  const resetRest = async () => {
    const r = await session.resetRest();
    setNotice(r.message);
  };

  // Keyboard shortcuts for what a performer repeats; ignored while typing in a field.
  useEffect(() => {
    const onKey = (e: KeyboardEvent) => {
      if (isTypingTarget(e.target)) return;
      if (e.ctrlKey || e.metaKey || e.altKey) return;
      const k = e.key.toLowerCase();
      if (k === 'r' && !e.shiftKey) void setRest();
      else if (k === 'r' && e.shiftKey) void resetRest();
      else if (k === 'p') setSettings((s) => ({ ...s, showPoints: !s.showPoints }));
      else if (k === 'm') setSettings((s) => ({ ...s, showMesh: !s.showMesh }));
      else if (k === 'a') setSettings((s) => ({ ...s, showAxes: !s.showAxes }));
      else if (k === 't') setSettings((s) => ({ ...s, trackingOnly: !s.trackingOnly }));
      else if (k === 'g' && retargetable(settings.meshId)) setRetargetMode(nextRetargetMode(retargetMode));
      else return;
      e.preventDefault();
    };
    window.addEventListener('keydown', onKey);
    return () => window.removeEventListener('keydown', onKey);
  });

  useEffect(() => {
    if (!notice) return;
    const t = setTimeout(() => setNotice(null), 3000);
    return () => clearTimeout(t);
  }, [notice]);

  const status = pageStatus({
    tracker: snapshot?.tracker ?? { kind: 'loading' },
    captureError,
    hasSource: snapshot?.sourceLabel != null,
    faceCount: snapshot?.faceCount ?? 0,
    msSinceFace: snapshot?.msSinceFace ?? Infinity,
    framesProcessed: snapshot?.framesProcessed ?? 0,
  });

  return (
    <div
      className={`app ${dragging ? 'dragging' : ''}`}
      onDragOver={(e) => {
        e.preventDefault();
        setDragging(true);
      }}
      onDragLeave={() => setDragging(false)}
      onDrop={(e) => {
        e.preventDefault();
        setDragging(false);
        const f = e.dataTransfer.files[0];
        if (f) void openFile(f);
      }}
    >
      <header className="topbar">
        <h1>Mimic</h1>
        <div className="source-bar" data-testid="source-bar">
          <button onClick={() => void startCamera()} data-testid="start-camera">Start camera</button>
          <select
            aria-label="Camera"
            value={settings.cameraId ?? ''}
            onChange={(e) => {
              const id = e.target.value || null;
              setSettings((s) => ({ ...s, cameraId: id }));
              if (session.currentSource?.kind === 'camera') void startCamera(id);
            }}
          >
            <option value="">Default camera</option>
            {cameras.map((c) => <option key={c.deviceId} value={c.deviceId}>{c.label}</option>)}
          </select>
          <select
            aria-label="Resolution"
            value={settings.resolution}
            onChange={(e) => {
              const resolution = e.target.value;
              setSettings((s) => ({ ...s, resolution }));
              // A running camera restarts at the new size; files keep their own.
              if (session.currentSource?.kind === 'camera') void startCamera(settings.cameraId, resolution);
            }}
          >
            <option value="640x480">640 × 480</option>
            <option value="1280x720">1280 × 720</option>
            <option value="1920x1080">1920 × 1080</option>
          </select>
          <button onClick={stopSource} data-testid="stop-source" disabled={!snapshot?.sourceLabel}>Stop</button>
          <button onClick={() => fileInput.current?.click()} data-testid="open-file">Open video or image…</button>
          <input
            ref={fileInput}
            type="file"
            accept="video/*,image/*"
            hidden
            data-testid="file-input"
            onChange={(e) => {
              const f = e.target.files?.[0];
              if (f) void openFile(f);
              e.target.value = '';
            }}
          />
          <button onClick={() => void setRest()} title="Hold a relaxed face, then press (R)" data-testid="set-rest">Set rest pose <kbd>R</kbd></button>
          <button onClick={() => void resetRest()} title="Shift+R">Clear rest</button>
        </div>
      </header>

      <div className={`status status-${status.tone}`} data-testid="status" data-state={status.state} role="status">
        {status.message}
        {snapshot && snapshot.faceCount > 0 && <span className="face-count" data-testid="face-count" data-count={snapshot.faceCount}> · {snapshot.faceCount} face{snapshot.faceCount > 1 ? 's' : ''}</span>}
        {notice && <span className="notice" data-testid="notice"> · {notice}</span>}
        {snapshot?.frameError && <span className="frame-error" data-testid="frame-error"> · Frames are failing: {snapshot.frameError}</span>}
      </div>

      <main className="stage">
        <section className={`preview ${settings.mirror ? 'mirrored' : ''}`} ref={preview} data-testid="preview">
          <canvas ref={overlay} className="overlay" data-testid="overlay" />
          {!snapshot?.sourceLabel && <div className="preview-empty">Camera preview<br /><small>Drop a video or image here</small></div>}
        </section>
        <div className={`characters ${settings.trackingOnly ? 'hidden' : ''}`}>
          <CharacterView
            title="Cutout"
            testId="cutout-panel"
            options={CUTOUT_CHARACTERS}
            selectedId={settings.cutoutId}
            onSelect={(id) => setSettings((s) => ({ ...s, cutoutId: id }))}
            create={createCutoutCharacter}
            onCharacter={onCutout}
          />
          <CharacterView
            title="Mesh"
            testId="mesh-panel"
            options={MESH_CHARACTERS}
            selectedId={settings.meshId}
            onSelect={(id) => setSettings((s) => ({ ...s, meshId: id }))}
            create={createMeshCharacter}
            onCharacter={onMesh}
          >
            {retargetable(settings.meshId) && (
              <RetargetPicker mode={retargetMode} onMode={setRetargetMode} status={snapshot?.retarget?.characterId === settings.meshId ? snapshot.retarget : null} />
            )}
            {stylisedRig(settings.meshId) && (
              <button onClick={() => setReviewing(settings.meshId)} data-testid="review-database" title="See the character's expression database by class and correct its labels">
                Review expression database
              </button>
            )}
          </CharacterView>
        </div>
        <TakesPanel session={session} cutoutId={settings.cutoutId} meshId={settings.meshId} />
      </main>

      <aside className="side">
        <details open className="expressions-details">
          <summary>Expressions</summary>
          <ExpressionsPanel session={session} settings={settings} cutoutSlots={cutoutSlots} />
        </details>
        <details open>
          <summary>Canonical expressions</summary>
          <CanonicalPanel
            ref={canonicalPanel}
            model={snapshot?.canonicalModel ?? null}
            status={
              snapshot?.canonicalNote
                ? snapshot.canonicalNote
                : settings.canonicalModel === 'off'
                ? 'Off (Settings → Tracking).'
                : snapshot?.canonicalPaused
                  ? 'Paused while a custom expression set drives the cutout.'
                  : snapshot?.canonical && !snapshot.canonical.ok
                  ? snapshot.canonical.message
                  : null
            }
          />
        </details>
        <details data-testid="identity-details" onToggle={(e) => { const open = e.currentTarget.open; setFaceOpen((f) => ({ ...f, identity: open })); }}>
          <summary>Semantic face: identity</summary>
          {faceOpen.identity && <IdentityPanel />}
        </details>
        <details data-testid="demos-details" onToggle={(e) => { const open = e.currentTarget.open; setFaceOpen((f) => ({ ...f, demos: open })); }}>
          <summary>Semantic face vs linear blendshapes</summary>
          {faceOpen.demos && <FaceModelDemos />}
        </details>
        <details data-testid="face-data-details" onToggle={(e) => { const open = e.currentTarget.open; setFaceOpen((f) => ({ ...f, data: open })); }}>
          <summary>Record face data</summary>
          {faceOpen.data && <FaceDataPanel session={session} />}
        </details>
        <StatsPanel snapshot={snapshot} />
        <SettingsPanel settings={settings} onChange={setSettings} />
        <details open>
          <summary>Blendshapes</summary>
          <BlendshapePanel ref={bsPanel} />
        </details>
      </aside>
      {reviewing && <ReviewGrid character={reviewing} onClose={() => setReviewing(null)} />}
      {dragging && <div className="drop-hint">Drop a video or image to animate from it</div>}
    </div>
  );
}
