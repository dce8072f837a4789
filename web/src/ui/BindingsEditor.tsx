/**
 * Which cutout artwork each expression shows: per expression, a choice per swap slot (whole-face
 * pose, mouth, eyes, brows) or "automatic" (the continuous rig decides). Applied when the smoothed
 * label changes; motion keeps running in between.
 */
import type { ExpressionBinding, ExpressionBindings } from '../characters/expressionBindings';
import { SWAP_SLOTS, type SwapSlot, type SwapSlotInfo } from '../characters/types';

const SLOT_NAMES: Record<SwapSlot, string> = { pose: 'Whole face', mouth: 'Mouth', eyes: 'Eyes', brows: 'Brows' };

export function BindingsEditor(props: {
  labels: readonly string[];
  slots: readonly SwapSlotInfo[] | null;
  bindings: ExpressionBindings;
  onChange: (b: ExpressionBindings) => void;
}) {
  const { labels, slots, bindings, onChange } = props;
  if (!slots) return <p className="muted">Choose a cutout character to bind artwork.</p>;
  const expressions = labels.filter((l) => l !== 'neutral');
  if (!expressions.length) return <p className="muted">Add an expression to bind artwork to it.</p>;
  const set = (label: string, slot: SwapSlot, id: string) => {
    const current: ExpressionBinding = bindings[label] ?? {};
    onChange({ ...bindings, [label]: { ...current, [slot]: id || null } });
  };
  return (
    <table className="bindings" data-testid="bindings">
      <thead>
        <tr>
          <th>Expression</th>
          {SWAP_SLOTS.map((s) => <th key={s}>{SLOT_NAMES[s]}</th>)}
        </tr>
      </thead>
      <tbody>
        {expressions.map((label) => (
          <tr key={label} data-label={label}>
            <td>{label}</td>
            {SWAP_SLOTS.map((slot) => {
              const info = slots.find((s) => s.slot === slot);
              const value = bindings[label]?.[slot] ?? '';
              return (
                <td key={slot}>
                  <select
                    aria-label={`${SLOT_NAMES[slot]} artwork for ${label}`}
                    data-testid={`binding-${label}-${slot}`}
                    value={value}
                    onChange={(e) => set(label, slot, e.target.value)}
                  >
                    <option value="">auto</option>
                    {info?.artwork.map((a) => <option key={a.id} value={a.id}>{a.label}</option>)}
                  </select>
                </td>
              );
            })}
          </tr>
        ))}
      </tbody>
    </table>
  );
}
