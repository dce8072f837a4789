/**
 * The open expression set on the server, and every change to it with its undo: sets, the open
 * set and its recordings, the selected expression; create / delete / import sets, add / delete
 * expressions, save / delete takes, upload clips; the last delete or retake can be undone.
 */
import { useCallback, useEffect, useRef, useState } from 'react';
import { api, type Expression, type ExpressionSet, type ExpressionSetSummary, type Recording, type RecordingData } from '../../api/client';
import { analyzeFiles } from '../../expressions/clipAnalyzer';
import type { BlockName } from '../../features';
import { describeTake, type RecordingBuilder } from '../../expressions/recording';
import { loadPrefs, type ExpressionPrefs } from '../../expressions/storage';
import type { Settings } from '../../state/settings';

export interface Undo {
  readonly what: string;
  readonly run: () => Promise<void>;
}

export interface SetStoreDeps {
  readonly info: (text: string) => void;
  readonly fail: (err: unknown) => void;
  readonly clearMessage: () => void;
  readonly setProgress: (p: { what: string; fraction: number } | null) => void;
  readonly updatePrefs: (f: (p: ExpressionPrefs) => ExpressionPrefs) => void;
}

export function useExpressionSet({ info, fail, clearMessage, setProgress, updatePrefs }: SetStoreDeps) {
  const [sets, setSets] = useState<ExpressionSetSummary[]>([]);
  const [loaded, setLoaded] = useState(false);
  const [set, setSet] = useState<ExpressionSet | null>(null);
  const [recordings, setRecordings] = useState<Record<number, Recording[]>>({});
  const [selectedId, setSelectedId] = useState<number | null>(null);
  const [undo, setUndo] = useState<Undo | null>(null);
  /** Thumbnails of the takes recorded in this page (uploads and older takes have none). */
  const thumbs = useRef(new Map<number, string[]>());

  const refreshSet = useCallback(async (setId: number) => {
    const s = await api.getSet(setId);
    const recs = await Promise.all(s.expressions.map((e) => api.listRecordings(e.id)));
    setSet(s);
    setRecordings(Object.fromEntries(s.expressions.map((e, i) => [e.id, recs[i]])));
    setSelectedId((cur) => (s.expressions.some((e) => e.id === cur) ? cur : (s.expressions[0]?.id ?? null)));
    return s;
  }, []);

  const openSet = useCallback(
    async (setId: number | null) => {
      clearMessage();
      setUndo(null);
      if (setId === null) {
        setSet(null);
        updatePrefs((p) => ({ ...p, lastSetId: null }));
        return;
      }
      try {
        await refreshSet(setId);
        updatePrefs((p) => ({ ...p, lastSetId: setId }));
      } catch (err) {
        setSet(null);
        updatePrefs((p) => ({ ...p, lastSetId: null }));
        fail(err);
      }
    },
    [refreshSet, updatePrefs, fail, clearMessage],
  );

  // Reopening the page restores the last set (and, through it, its trained model).
  useEffect(() => {
    void (async () => {
      try {
        const list = await api.listSets();
        setSets(list);
        const last = loadPrefs().lastSetId;
        if (last !== null && list.some((s) => s.id === last)) await openSet(last);
        else if (last !== null) {
          updatePrefs((p) => ({ ...p, lastSetId: null }));
          info('The set used last time no longer exists on this server.');
        }
      } catch (err) {
        fail(err);
      } finally {
        setLoaded(true);
      }
    })();
    // eslint-disable-next-line react-hooks/exhaustive-deps
  }, []);

  const reloadSets = async () => setSets(await api.listSets());

  /** A new set with these feature blocks, opened; null when it could not be created (the message says why). */
  const createSet = async (name: string, featureBlocks: readonly BlockName[]): Promise<ExpressionSet | null> => {
    try {
      const s = await api.createSet({ name, featureBlocks: [...featureBlocks] });
      await reloadSets();
      await openSet(s.id);
      info(`Set "${s.name}" created. Record neutral first, then add expressions.`);
      return s;
    } catch (err) {
      fail(err);
      return null;
    }
  };

  const deleteSet = async () => {
    if (!set) return;
    if (!window.confirm(`Delete the set "${set.name}" with all its recordings and models? Export it first to keep a copy.`)) return;
    try {
      await api.deleteSet(set.id);
      await reloadSets();
      await openSet(null);
      info(`Set "${set.name}" deleted.`);
    } catch (err) {
      fail(err);
    }
  };

  const importSet = async (file: File) => {
    try {
      setProgress({ what: `Importing ${file.name}`, fraction: 0.5 });
      const s = await api.importSet(await file.text());
      await reloadSets();
      await openSet(s.id);
      info(`Imported "${s.name}" (${s.expressions.length} expressions).`);
    } catch (err) {
      fail(err);
    } finally {
      setProgress(null);
    }
  };

  /** After "Teach Mimic your face" made a set: list it and open it. */
  const adoptSet = async (setId: number) => {
    await reloadSets();
    await openSet(setId);
  };

  /** Add an expression to the open set; true when it was added. */
  const addExpression = async (name: string): Promise<boolean> => {
    if (!set || !name) return false;
    try {
      const e = await api.addExpression(set.id, name);
      await refreshSet(set.id);
      setSelectedId(e.id);
      info(`Added "${e.name}". Press C (or Record) and hold the expression.`);
      return true;
    } catch (err) {
      fail(err);
      return false;
    }
  };

  const deleteExpression = async (e: Expression) => {
    if (!set) return;
    try {
      const kept = await Promise.all((recordings[e.id] ?? []).map((r) => api.getRecordingFrames(r.id)));
      await api.deleteExpression(e.id);
      await refreshSet(set.id);
      const setId = set.id;
      setUndo({
        what: `deleting "${e.name}"`,
        run: async () => {
          const restored = await api.addExpression(setId, e.name);
          for (const data of kept) await api.addRecording(restored.id, data);
          await refreshSet(setId);
        },
      });
      info(`Deleted "${e.name}".`);
    } catch (err) {
      fail(err);
    }
  };

  const deleteRecording = async (r: Recording) => {
    if (!set) return;
    try {
      const data = await api.getRecordingFrames(r.id);
      await api.deleteRecording(r.id);
      await refreshSet(set.id);
      const setId = set.id;
      const pics = thumbs.current.get(r.id);
      setUndo({
        what: 'deleting the take',
        run: async () => {
          const back = await api.addRecording(r.expressionId, data);
          if (pics) thumbs.current.set(back.id, pics);
          await refreshSet(setId);
        },
      });
    } catch (err) {
      fail(err);
    }
  };

  /** Store a take (a retake replaces `replaceId`, undoably). */
  const saveTake = async (expressionId: number, replaceId: number | null, data: RecordingData, pics: string[]) => {
    if (!set) return;
    const setId = set.id;
    const previous = replaceId !== null ? await api.getRecordingFrames(replaceId) : null;
    const saved = replaceId !== null ? await api.replaceRecording(replaceId, data) : await api.addRecording(expressionId, data);
    thumbs.current.set(saved.id, pics);
    await refreshSet(setId);
    if (previous && replaceId !== null) {
      setUndo({ what: 'the retake', run: async () => void (await api.replaceRecording(replaceId, previous), await refreshSet(setId)) });
    }
  };

  /** Clips or images as an expression's examples, each analysed in the page. */
  const uploadFiles = async (expressionId: number, files: File[], settings: Settings) => {
    if (!set || !files.length) return;
    try {
      const results = await analyzeFiles(files, set.featureBlocks as RecordingBuilder['blocks'], (p) =>
        setProgress({ what: `Analysing ${p.file}`, fraction: p.fraction }),
        settings,
      );
      const lines: string[] = [];
      for (const { file, builder } of results) {
        const counts = builder.counts;
        if (counts.kept === 0) {
          lines.push(`${file}: no usable face found`);
          continue;
        }
        const saved = await api.addRecording(expressionId, builder.toRecordingData());
        thumbs.current.delete(saved.id);
        lines.push(`${file}: ${describeTake(counts, 1)}`);
      }
      await refreshSet(set.id);
      const anyKept = results.some((r) => r.builder.counts.kept > 0);
      (anyKept ? info : (t: string) => fail(new Error(t)))(lines.join('; '));
    } catch (err) {
      fail(err);
    } finally {
      setProgress(null);
    }
  };

  const runUndo = async () => {
    if (!undo) return;
    setUndo(null);
    try {
      await undo.run();
      info(`Undid ${undo.what}.`);
    } catch (err) {
      fail(err);
    }
  };

  return {
    sets, loaded, set, recordings, selectedId, setSelectedId, undo, thumbs,
    refreshSet, openSet, createSet, deleteSet, importSet, adoptSet,
    addExpression, deleteExpression, deleteRecording, saveTake, uploadFiles, runUndo,
  };
}
