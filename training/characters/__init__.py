"""Seed 001 (DeepExpr) on the Python side: the stylised characters' expression databases that
`npm run characters:db` renders, the networks trained on them, and their evaluation."""
