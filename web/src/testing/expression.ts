/** The expression a hand-made FrameResult carries: the decision of its recognisers on a fresh state, as the worker would decide one frame. */
import { DEFAULT_DECISION_SETTINGS, INITIAL_DECISION_STATE, decideExpression, type Expression, type RecogniserAnswer } from '../classify/decision';

export function expressionOf(face: boolean, recognition: RecogniserAnswer | null, canonical: RecogniserAnswer | null = null): Expression {
  return decideExpression(INITIAL_DECISION_STATE, { face, recognition, canonical }, DEFAULT_DECISION_SETTINGS)[1];
}
