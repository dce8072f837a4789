"""The semantic deep face model (seed 003): identity VAE encoder, expression VAE encoder, decoder.

Modules: config (presets), topology (canonical mesh, blendshape names), synthetic (generator),
dataset (OBJ/CSV import), model, linear (blendshape baseline), blendweights (least-squares solve),
landmarks (2D landmark → expression code), capture (a tracked frame → canonical-space vertices),
train / evaluate / export / ship / vectors (commands). See docs/vae.md.
"""
