/** A panel that hosts one character (cutout or mesh) and a picker among its kind. */
import { useEffect, useRef, type ReactNode } from 'react';
import type { Character } from '../characters/types';

interface Props {
  title: string;
  testId: string;
  options: readonly { id: string; displayName: string }[];
  selectedId: string;
  onSelect: (id: string) => void;
  /** Build the character; the view mounts, resizes and disposes it. */
  create: (id: string) => Character;
  onCharacter: (c: Character | null) => void;
  /** More controls for the header (the mesh character's retarget mode). */
  children?: ReactNode;
}

export function CharacterView({ title, testId, options, selectedId, onSelect, create, onCharacter, children }: Props) {
  const host = useRef<HTMLDivElement>(null);
  useEffect(() => {
    const el = host.current;
    if (!el) return;
    const c = create(selectedId);
    c.mount(el);
    const ro = new ResizeObserver(([entry]) => c.resize(entry.contentRect.width, entry.contentRect.height));
    ro.observe(el);
    c.resize(el.clientWidth, el.clientHeight);
    onCharacter(c);
    return () => {
      ro.disconnect();
      onCharacter(null);
      c.dispose();
    };
  }, [selectedId, create, onCharacter]);
  return (
    <section className="character-panel" data-testid={testId}>
      <header>
        <h2>{title}</h2>
        <select value={selectedId} onChange={(e) => onSelect(e.target.value)} aria-label={`${title} character`}>
          {options.map((o) => (
            <option key={o.id} value={o.id}>{o.displayName}</option>
          ))}
        </select>
        {children}
      </header>
      <div className="character-host" ref={host} />
    </section>
  );
}
