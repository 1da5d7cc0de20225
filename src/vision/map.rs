//! Marker map building (pairwise marker poses, pose graph, bundle adjustment).
