# grid=paper is grid=rotated: the publication grid of the rotated window.
defaults:
  - rotated
  - _self_
