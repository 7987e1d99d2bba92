//! The build: [`Bvh::new`], and the binned SAH build of the binary tree that the 4-wide
//! trees are collapsed from (`collapse.rs`).

use sss_kernel::Vec3;

use super::collapse::{collapse, collapse_sah, leaves, relink, subtree_ranges};
use super::layout::{Pair, EMPTY_NODE, MAX_LINK_INDEX};
use super::{Bvh, MAX_LEAF};
use crate::mesh::{Aabb, Mesh};

/// Number of SAH bins on each axis (fewer for small nodes: [`bins_for`]).
const BINS: usize = 32;
/// Depth beyond which the build splits at the object median (so depth ≤ 48 + 32).
const SAH_MAX_DEPTH: usize = 48;

impl Bvh {
    /// Builds the BVH over the mesh's triangles (any mesh: validation is the caller's
    /// business, but indices must be in range, and there must be fewer than 2^28
    /// triangles, or this panics).
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        let n = mesh.triangles.len();
        assert!(n <= MAX_LINK_INDEX, "too many triangles for a BVH: {n}");
        let mut tri_bounds = Vec::with_capacity(n);
        let mut centroids = Vec::with_capacity(n);
        for i in 0..n {
            let [a, b, c] = mesh.corners(i);
            let bb = Aabb::EMPTY.grow(a).grow(b).grow(c);
            tri_bounds.push(bb);
            centroids.push(bb.center());
        }
        let mut builder = Builder {
            tri_bounds: &tri_bounds,
            centroids: &centroids,
            indices: (0..n as u32).collect(),
            pairs: Vec::with_capacity(n.max(1)),
            depth: 0,
        };
        builder.pairs.push(Pair([EMPTY_NODE; 2]));
        if n > 0 {
            builder.build(n);
        }
        let mut tris = Vec::with_capacity(n);
        let mut normals = Vec::with_capacity(n);
        for &i in &builder.indices {
            let [a, b, c] = mesh.corners(i as usize);
            tris.push([a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z]);
            normals.push(face_normal(a, b, c));
        }
        let bounds = if n > 0 {
            builder.pairs[0].0[0].aabb()
        } else {
            Aabb::EMPTY
        };
        let ranges = subtree_ranges(&builder.pairs);
        let mut ray_nodes = collapse_sah(&builder.pairs, &ranges);
        let (mut leaves, mut leaf_ids, at) =
            leaves(&mut ray_nodes, &tris, &normals, &builder.indices);
        let mut nodes = collapse(&builder.pairs);
        relink(&mut nodes, &at);
        // The trees and packets grow by pushes: give back what the growth over-reserved.
        nodes.shrink_to_fit();
        ray_nodes.shrink_to_fit();
        leaves.shrink_to_fit();
        leaf_ids.shrink_to_fit();
        Self {
            nodes,
            ray_nodes,
            leaves,
            leaf_ids,
            tris,
            normals,
            ids: builder.indices,
            bounds,
            depth: builder.depth,
        }
    }
}

#[derive(Clone, Copy)]
struct Bin {
    bounds: Aabb,
    count: u32,
}

struct Builder<'a> {
    tri_bounds: &'a [Aabb],
    centroids: &'a [Vec3],
    indices: Vec<u32>,
    pairs: Vec<Pair>,
    depth: usize,
}

/// A node to subdivide: where it lives, its triangle range and depth.
struct Task {
    pair: usize,
    slot: usize,
    first: usize,
    count: usize,
    depth: usize,
}

impl Builder<'_> {
    fn range_bounds(&self, first: usize, count: usize) -> (Aabb, Aabb) {
        let mut b = Aabb::EMPTY;
        let mut c = Aabb::EMPTY;
        for &i in &self.indices[first..first + count] {
            b = b.union(self.tri_bounds[i as usize]);
            c = c.grow(self.centroids[i as usize]);
        }
        (b, c)
    }

    /// The best binned-SAH split (axis, bin boundary) and its cost, if any split exists.
    fn best_split(&self, first: usize, count: usize, cb: &Aabb) -> Option<(usize, usize, f32)> {
        let mut best: Option<(usize, usize, f32)> = None;
        for axis in 0..3 {
            let lo = cb.min[axis];
            let hi = cb.max[axis];
            let width = hi - lo;
            if width.is_nan() || width <= 0.0 {
                continue;
            }
            let nb = bins_for(count);
            let scale = nb as f32 / (hi - lo);
            let mut bins = [Bin {
                bounds: Aabb::EMPTY,
                count: 0,
            }; BINS];
            for &i in &self.indices[first..first + count] {
                let k = bin_of(self.centroids[i as usize][axis], lo, scale, nb);
                bins[k].bounds = bins[k].bounds.union(self.tri_bounds[i as usize]);
                bins[k].count += 1;
            }
            // Sweep from the right: suffix areas and counts.
            let mut right_area = [0.0_f32; BINS];
            let mut right_count = [0_u32; BINS];
            let mut acc = Aabb::EMPTY;
            let mut n = 0;
            for k in (1..nb).rev() {
                acc = acc.union(bins[k].bounds);
                n += bins[k].count;
                right_area[k] = acc.area();
                right_count[k] = n;
            }
            let mut acc = Aabb::EMPTY;
            let mut n = 0;
            for k in 1..nb {
                acc = acc.union(bins[k - 1].bounds);
                n += bins[k - 1].count;
                if n == 0 || right_count[k] == 0 {
                    continue;
                }
                let cost = acc.area() * n as f32 + right_area[k] * right_count[k] as f32;
                if best.is_none_or(|(_, _, c)| cost < c) {
                    best = Some((axis, k, cost));
                }
            }
        }
        best
    }

    fn build(&mut self, count: usize) {
        let mut tasks = vec![Task {
            pair: 0,
            slot: 0,
            first: 0,
            count,
            depth: 1,
        }];
        while let Some(task) = tasks.pop() {
            let (bounds, cb) = self.range_bounds(task.first, task.count);
            self.depth = self.depth.max(task.depth);
            let node = &mut self.pairs[task.pair].0[task.slot];
            node.min = bounds.min.to_array();
            node.max = bounds.max.to_array();
            let Task {
                first,
                count,
                depth,
                ..
            } = task;
            let leaf = |this: &mut Self| {
                let node = &mut this.pairs[task.pair].0[task.slot];
                node.first = first as u32;
                node.count = count as u32;
            };
            if count <= 1 {
                leaf(self);
                continue;
            }
            let mid = if depth < SAH_MAX_DEPTH {
                match self.best_split(first, count, &cb) {
                    Some((axis, k, cost)) => {
                        // Cost in units of one triangle test; one traversal step costs 1.
                        let area = bounds.area();
                        let split_cost = 1.0 + cost / area;
                        if count <= MAX_LEAF && (split_cost.is_nan() || split_cost >= count as f32)
                        {
                            leaf(self);
                            continue;
                        }
                        let lo = cb.min[axis];
                        let nb = bins_for(count);
                        let scale = nb as f32 / (cb.max[axis] - lo);
                        let centroids = self.centroids;
                        let slice = &mut self.indices[first..first + count];
                        first
                            + partition(slice, |&i| {
                                bin_of(centroids[i as usize][axis], lo, scale, nb) < k
                            })
                    }
                    None => {
                        if count <= MAX_LEAF {
                            leaf(self);
                            continue;
                        }
                        self.median_split(first, count, &cb)
                    }
                }
            } else {
                if count <= MAX_LEAF {
                    leaf(self);
                    continue;
                }
                self.median_split(first, count, &cb)
            };
            let child_pair = self.pairs.len();
            self.pairs.push(Pair([EMPTY_NODE; 2]));
            let node = &mut self.pairs[task.pair].0[task.slot];
            node.first = child_pair as u32;
            node.count = 0;
            tasks.push(Task {
                pair: child_pair,
                slot: 1,
                first: mid,
                count: first + count - mid,
                depth: depth + 1,
            });
            tasks.push(Task {
                pair: child_pair,
                slot: 0,
                first,
                count: mid - first,
                depth: depth + 1,
            });
        }
    }

    /// Splits at the object median along the widest centroid axis (index order breaks ties).
    fn median_split(&mut self, first: usize, count: usize, cb: &Aabb) -> usize {
        let e = cb.extent();
        let axis = if e.x >= e.y && e.x >= e.z {
            0
        } else if e.y >= e.z {
            1
        } else {
            2
        };
        let centroids = self.centroids;
        let half = count / 2;
        self.indices[first..first + count].select_nth_unstable_by(half, |&i, &j| {
            centroids[i as usize][axis]
                .total_cmp(&centroids[j as usize][axis])
                .then(i.cmp(&j))
        });
        first + half
    }
}

fn bin_of(x: f32, lo: f32, scale: f32, bins: usize) -> usize {
    let k = ((x - lo) * scale) as usize; // `as` saturates: NaN → 0
    k.min(bins - 1)
}

/// Fewer bins for small nodes, where 32 would cost more than they gain.
fn bins_for(count: usize) -> usize {
    if count <= 16 {
        8
    } else if count <= 256 {
        16
    } else {
        BINS
    }
}

/// Stable-enough in-place partition: moves the elements satisfying `pred` to the front,
/// returns their number.
fn partition<T>(slice: &mut [T], pred: impl Fn(&T) -> bool) -> usize {
    let mut i = 0;
    let mut j = slice.len();
    while i < j {
        if pred(&slice[i]) {
            i += 1;
        } else {
            j -= 1;
            slice.swap(i, j);
        }
    }
    i
}

/// Unit normal of (a, b, c), computed in f64 (zero if degenerate).
fn face_normal(a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    use crate::mesh::{cross, dvec, norm, sub};
    let n = cross(sub(dvec(b), dvec(a)), sub(dvec(c), dvec(a)));
    let l = norm(n);
    if l > 0.0 {
        Vec3::new((n[0] / l) as f32, (n[1] / l) as f32, (n[2] / l) as f32)
    } else {
        Vec3::ZERO
    }
}
