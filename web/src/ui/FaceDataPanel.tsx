/**
 * "Record face data": explicit consent (what is stored, where, how to delete), a performer name,
 * then a guided capture — neutral for 3 s, then eight expressions for 2 s each, each after a
 * countdown — whose frames (canonical vertices with rigid head motion removed + blendshapes) go to
 * the server per expression. Lists the recorded sessions with Delete, and "Use my face": the
 * session's mean neutral through the identity encoder becomes an identity of the semantic face.
 */
import { useCallback, useEffect, useRef, useState } from 'react';
import type { SessionPort } from '../session/port';
import { loadCanonicalFaceMesh } from '../characters/mesh/canonicalMesh';
import { sharedFaceModel } from '../faceModel/client';
import { semanticFaceControls } from '../faceModel/controls';
import { faceDataApi, type FacePerformer } from '../faceModel/faceDataApi';
import { CONSENT_TEXT, COUNTDOWN_SECONDS, GUIDED_STEPS, StepCollector, stepDone } from '../faceModel/recording';
import './faceModel.css';

type Phase =
  | { kind: 'idle' }
  | { kind: 'countdown'; step: number; secondsLeft: number }
  | { kind: 'recording'; step: number; secondsLeft: number; frames: number }
  | { kind: 'uploading'; step: number };

const sleep = (ms: number) => new Promise((r) => setTimeout(r, ms));
const errText = (err: unknown) => (err instanceof Error ? err.message : String(err));

export function FaceDataPanel({ session }: { session: SessionPort }) {
  const [performers, setPerformers] = useState<FacePerformer[] | null>(null);
  const [performerId, setPerformerId] = useState<number | null>(null);
  const [name, setName] = useState('');
  const [agreed, setAgreed] = useState(false);
  const [phase, setPhase] = useState<Phase>({ kind: 'idle' });
  const [log, setLog] = useState<string[]>([]);
  const [error, setError] = useState<string | null>(null);
  const [confirm, setConfirm] = useState<string | null>(null);
  const [usedSession, setUsedSession] = useState<number | null>(null);
  const cancelled = useRef(false);

  const refresh = useCallback(async () => {
    try {
      const list = await faceDataApi.listPerformers();
      setPerformers(list);
      setPerformerId((cur) => (cur !== null && list.some((p) => p.id === cur) ? cur : null));
    } catch (err) {
      setError(errText(err));
      setPerformers([]);
    }
  }, []);
  useEffect(() => void refresh(), [refresh]);

  const register = async () => {
    setError(null);
    try {
      const p = await faceDataApi.createPerformer(name.trim(), CONSENT_TEXT);
      setAgreed(false);
      setName('');
      await refresh();
      setPerformerId(p.id);
    } catch (err) {
      setError(errText(err));
    }
  };

  const record = async () => {
    if (performerId === null) return;
    setError(null);
    setLog([]);
    cancelled.current = false;
    let sessionId: number | null = null;
    try {
      const mesh = await loadCanonicalFaceMesh();
      sessionId = (await faceDataApi.createSession(performerId)).id;
      for (let s = 0; s < GUIDED_STEPS.length; s++) {
        const step = GUIDED_STEPS[s];
        for (let left = COUNTDOWN_SECONDS; left > 0; left -= 0.5) {
          if (cancelled.current) throw new Error('Recording stopped; the frames uploaded so far are kept (delete the session below to remove them).');
          setPhase({ kind: 'countdown', step: s, secondsLeft: left });
          await sleep(500);
        }
        const collector = new StepCollector(mesh.positionsCm);
        const t0 = performance.now();
        const stop = session.addFrameListener((r) => collector.add(r));
        try {
          while (!stepDone(step, performance.now() - t0, collector.frames.length)) {
            if (cancelled.current) throw new Error('Recording stopped; the frames uploaded so far are kept (delete the session below to remove them).');
            setPhase({ kind: 'recording', step: s, secondsLeft: Math.max(0, step.seconds - (performance.now() - t0) / 1000), frames: collector.frames.length });
            await sleep(100);
          }
        } finally {
          stop();
        }
        if (collector.frames.length === 0) {
          if (step.expression === 'neutral') throw new Error(`No usable neutral frames (${collector.summary()}): start the camera, face it, and record again.`);
          setLog((l) => [...l, `${step.expression}: skipped — ${collector.summary()}`]);
          continue;
        }
        setPhase({ kind: 'uploading', step: s });
        await faceDataApi.uploadFrames(sessionId, step.expression, collector.frames);
        setLog((l) => [...l, `${step.expression}: ${collector.summary()}`]);
      }
      setLog((l) => [...l, `Session ${sessionId} recorded.`]);
    } catch (err) {
      setError(errText(err));
      // A session that never got its neutral is no identity: remove it rather than leave it empty.
      if (sessionId !== null && !cancelled.current) {
        const performer = (await faceDataApi.listPerformers().catch(() => [])).find((p) => p.id === performerId);
        const sess = performer?.sessions?.find((x) => x.id === sessionId);
        if (sess && !sess.expressions.neutral) await faceDataApi.deleteSession(sessionId).catch(() => {});
      }
    } finally {
      setPhase({ kind: 'idle' });
      await refresh();
    }
  };

  const useMyFace = async (p: FacePerformer, sessionId: number) => {
    setError(null);
    try {
      const neutral = await faceDataApi.getNeutral(sessionId);
      const zId = await sharedFaceModel().encodeIdentity(Float32Array.from(neutral.vertices));
      const key = `face:${sessionId}`;
      semanticFaceControls.update((c) => ({
        recorded: [...c.recorded.filter((r) => r.key !== key), { key, label: `${p.name} (session ${sessionId})`, zId }],
        identityA: key,
        identityB: null,
        blend: 0,
      }));
      setUsedSession(sessionId);
    } catch (err) {
      setError(errText(err));
    }
  };

  /** Forget identities made from deleted sessions (the panel must not keep showing deleted data). */
  const forget = (sessionIds: number[]) => {
    const keys = new Set(sessionIds.map((id) => `face:${id}`));
    semanticFaceControls.update((c) => ({
      recorded: c.recorded.filter((r) => !keys.has(r.key)),
      identityA: keys.has(c.identityA) ? 'sample:1' : c.identityA,
      identityB: c.identityB && keys.has(c.identityB) ? null : c.identityB,
    }));
    if (usedSession !== null && sessionIds.includes(usedSession)) setUsedSession(null);
  };

  const remove = async (what: { performer: FacePerformer } | { sessionId: number }) => {
    setConfirm(null);
    setError(null);
    try {
      if ('performer' in what) {
        await faceDataApi.deletePerformer(what.performer.id);
        forget((what.performer.sessions ?? []).map((s) => s.id));
      } else {
        await faceDataApi.deleteSession(what.sessionId);
        forget([what.sessionId]);
      }
    } catch (err) {
      setError(errText(err));
    }
    await refresh();
  };

  const busy = phase.kind !== 'idle';
  const current = performers?.find((p) => p.id === performerId) ?? null;
  const stepIndex = phase.kind === 'idle' ? -1 : phase.step;
  return (
    <div className="face-data" data-testid="face-data-panel" data-phase={phase.kind}>
      {performers && performers.length > 0 && (
        <label className="fm-row">Recording as
          <select value={performerId ?? ''} onChange={(e) => setPerformerId(e.target.value ? Number(e.target.value) : null)} disabled={busy} data-testid="face-data-performer">
            <option value="">New performer…</option>
            {performers.map((p) => <option key={p.id} value={p.id}>{p.name}</option>)}
          </select>
        </label>
      )}
      {performerId === null && (
        <div className="fm-consent" data-testid="face-data-consent" role="group" aria-label="Consent">
          <strong>Before anything is recorded</strong>
          <span>{CONSENT_TEXT}</span>
          <label className="fm-row">Your name (as listed)
            <input value={name} onChange={(e) => setName(e.target.value)} maxLength={64} data-testid="face-data-name" />
          </label>
          <label>
            <input type="checkbox" checked={agreed} onChange={(e) => setAgreed(e.target.checked)} data-testid="face-data-agree" /> I have read this and agree
          </label>
          <button disabled={!agreed || !name.trim()} onClick={() => void register()} data-testid="face-data-register">Agree and continue</button>
        </div>
      )}
      {current && (
        <>
          <div className="fm-row">
            <button disabled={busy} onClick={() => void record()} data-testid="face-data-record">Record a session (~{GUIDED_STEPS.reduce((s, x) => s + x.seconds + COUNTDOWN_SECONDS, 0)} s)</button>
            {busy && <button onClick={() => (cancelled.current = true)} data-testid="face-data-stop">Stop</button>}
          </div>
          <p className="muted fm-note">Start the camera first. Hold each face until the next prompt.</p>
        </>
      )}
      {busy && (
        <div data-testid="face-data-progress" data-step={stepIndex} data-expression={GUIDED_STEPS[stepIndex]?.expression ?? ''}>
          <p className="fm-prompt" data-testid="face-data-prompt">
            {phase.kind === 'countdown' && `${GUIDED_STEPS[phase.step].prompt} in ${Math.ceil(phase.secondsLeft)}…`}
            {phase.kind === 'recording' && `${GUIDED_STEPS[phase.step].prompt} — hold (${phase.secondsLeft.toFixed(1)} s, ${phase.frames} frames)`}
            {phase.kind === 'uploading' && `Saving "${GUIDED_STEPS[phase.step].expression}"…`}
          </p>
          <div className="fm-progress"><div style={{ width: `${(100 * (stepIndex + (phase.kind === 'uploading' ? 1 : 0))) / GUIDED_STEPS.length}%` }} /></div>
          <span className="muted fm-note">Step {stepIndex + 1} of {GUIDED_STEPS.length}</span>
        </div>
      )}
      {log.length > 0 && <ul className="fm-sessions" data-testid="face-data-log">{log.map((l, i) => <li key={i}>{l}</li>)}</ul>}
      {error && <p className="fm-error" role="alert" data-testid="face-data-error">{error}</p>}
      {performers && performers.length > 0 && (
        <div>
          <strong>Recorded</strong>
          <ul className="fm-sessions" data-testid="face-data-sessions">
            {performers.map((p) => (
              <li key={p.id} data-performer={p.name} style={{ flexDirection: 'column', alignItems: 'stretch' }}>
                <div className="fm-row" style={{ justifyContent: 'space-between' }}>
                  <span>{p.name}</span>
                  {confirm === `p${p.id}`
                    ? <span><button onClick={() => void remove({ performer: p })} data-testid="face-data-confirm-delete">Delete {p.name} and all their data</button> <button onClick={() => setConfirm(null)}>Keep</button></span>
                    : <button disabled={busy} onClick={() => setConfirm(`p${p.id}`)} data-testid="face-data-delete-performer">Delete all my data…</button>}
                </div>
                <ul className="fm-sessions">
                  {(p.sessions ?? []).map((s) => (
                    <li key={s.id} data-testid="face-data-session" data-session-id={s.id} data-frames={s.frameCount}>
                      <span>Session {s.id} · {s.frameCount} frames ({s.expressions.neutral ?? 0} neutral, {Object.keys(s.expressions).length} expressions)</span>
                      <span>
                        <button disabled={busy || !s.expressions.neutral} onClick={() => void useMyFace(p, s.id)} data-testid="face-data-use" data-active={usedSession === s.id}>
                          {usedSession === s.id ? 'In use' : 'Use my face'}
                        </button>{' '}
                        {confirm === `s${s.id}`
                          ? <button onClick={() => void remove({ sessionId: s.id })} data-testid="face-data-confirm-delete">Really delete</button>
                          : <button disabled={busy} onClick={() => setConfirm(`s${s.id}`)} data-testid="face-data-delete-session">Delete</button>}
                      </span>
                    </li>
                  ))}
                </ul>
              </li>
            ))}
          </ul>
        </div>
      )}
    </div>
  );
}
