//! The binary tree collapsed into 4-wide nodes, twice: by opening the child of largest
//! area (the closest-point query's tree, with the binary tree's leaves) and by surface area
//! (the ray and ball queries' tree, whose leaves may be any subtree of at most
//! [`MAX_LEAF`] triangles); and the leaves packed into leaf packets, first fit per node.

// The four-lane loops index several arrays in lockstep (that is what vectorises).
#![allow(clippy::needless_range_loop)]

use sss_kernel::Vec3;
use wide::f32x4;

use super::layout::{Leaf, Node, Node4, Pair, EMPTY_LEAF, EMPTY_NODE4, LINK_BITS, LINK_LANES};
use super::MAX_LEAF;

/// The triangle range (first, count) under each sibling pair of the binary tree (the
/// subtree of the node whose `first` names the pair): children are pushed after their
/// parents, so one sweep from the end sees every pair's children first.
pub(super) fn subtree_ranges(pairs: &[Pair]) -> Vec<(u32, u32)> {
    let mut ranges = vec![(0, 0); pairs.len()];
    for p in (0..pairs.len()).rev() {
        let [a, b] = pairs[p].0.map(|n| {
            if n.count > 0 {
                (n.first, n.count)
            } else {
                ranges.get(n.first as usize).copied().unwrap_or((0, 0))
            }
        });
        ranges[p] = (a.0.min(b.0), a.1 + b.1);
    }
    ranges
}

/// Collapses the binary tree into 4-wide nodes: each node takes its binary children and
/// repeatedly opens the interior one of largest surface area until it has four (the
/// closest-point query's tree). Leaf lanes are linked `first << LINK_BITS | count`.
pub(super) fn collapse(pairs: &[Pair]) -> Vec<Node4> {
    let mut nodes = vec![EMPTY_NODE4];
    let root = pairs[0].0[0];
    if root.count == 0 && root.first == 0 {
        return nodes; // empty tree
    }
    let children = |n: &Node| pairs[n.first as usize].0;
    let leaf = |n: &Node| (n.count > 0).then_some((n.first, n.count));
    let mut todo = vec![(root, 0_usize)];
    while let Some((bin, at)) = todo.pop() {
        let mut lanes: Vec<Node> = if leaf(&bin).is_some() {
            vec![bin]
        } else {
            children(&bin).to_vec()
        };
        while lanes.len() < 4 {
            let open = lanes
                .iter()
                .enumerate()
                .filter(|(_, l)| leaf(l).is_none())
                .max_by(|(_, a), (_, b)| a.aabb().area().total_cmp(&b.aabb().area()))
                .map(|(i, _)| i);
            let Some(i) = open else { break };
            let [a, b] = children(&lanes[i]);
            lanes.splice(i..=i, [a, b]);
        }
        let mut bx = [[f32::INFINITY; 4]; 6];
        let mut node = EMPTY_NODE4;
        for (i, l) in lanes.iter().enumerate() {
            for a in 0..3 {
                bx[a][i] = l.min[a];
                bx[3 + a][i] = l.max[a];
            }
            node.valid |= 1 << i;
            if let Some((first, count)) = leaf(l) {
                node.leaves |= 1 << i;
                node.link[i] = first << LINK_BITS | count;
            } else {
                node.link[i] = (nodes.len() as u32) << LINK_BITS;
                todo.push((*l, nodes.len()));
                nodes.push(EMPTY_NODE4);
            }
        }
        [
            node.min_x, node.min_y, node.min_z, node.max_x, node.max_y, node.max_z,
        ] = bx.map(f32x4::new);
        nodes[at] = node;
    }
    nodes
}

/// Relative cost of a 4-wide node test and of a leaf packet test in [`collapse_sah`].
/// (The tree barely depends on their ratio: 0.5 to 3 changed the instructions per ray by
/// at most 0.1 %.)
const COST_NODE: f32 = 1.0;
const COST_LEAF: f32 = 1.0;

/// Collapses the binary tree into the ray and ball queries' 4-wide tree by surface area
/// (the dynamic programme of Ylitie, Karras and Laine, HPG 2017, for four lanes): for each
/// binary node and k ≤ 4, the least SAH cost of covering its subtree with at most k lanes,
/// each either a leaf (a subtree of at most [`MAX_LEAF`] triangles) or a new 4-wide node;
/// then the tree of the choices. Lanes keep the binary tree's left-to-right order. Leaf
/// lanes are linked `first << LINK_BITS | count`, for [`leaves`] to pack.
pub(super) fn collapse_sah(pairs: &[Pair], ranges: &[(u32, u32)]) -> Vec<Node4> {
    let mut nodes = vec![EMPTY_NODE4];
    let root = pairs[0].0[0];
    if root.count == 0 && root.first == 0 {
        return nodes; // empty tree
    }
    let node = |id: usize| &pairs[id / 2].0[id % 2];
    let range = |n: &Node| {
        if n.count > 0 {
            (n.first, n.count)
        } else {
            ranges[n.first as usize]
        }
    };
    // cost[id][k]: the least cost of the subtree of binary node id = 2·pair + slot in at
    // most k lanes (k = 1..=4); how[id][k]: 0 for one lane (`leaf[id]` says which kind),
    // else k1, the lanes given to the left child (k − k1 to the right).
    let n = 2 * pairs.len();
    let mut cost = vec![[f32::INFINITY; 5]; n];
    let mut how = vec![[0_u8; 5]; n];
    let mut leaf = vec![false; n];
    // The best split of k lanes between the children of pair c.
    let split = |cost: &[[f32; 5]], c: usize, k: usize| {
        (1..k)
            .map(|k1| (cost[2 * c][k1] + cost[2 * c + 1][k - k1], k1))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap_or((f32::INFINITY, 0))
    };
    for id in (0..n).rev() {
        let b = node(id);
        let area = b.aabb().area();
        let area = if area.is_finite() { area } else { f32::MAX };
        let fits = range(b).1 as usize <= MAX_LEAF;
        let as_leaf = if fits {
            area * COST_LEAF
        } else {
            f32::INFINITY
        };
        if b.count > 0 || b.first == 0 {
            // A binary leaf (or an unused slot: never reached).
            cost[id] = [as_leaf; 5];
            leaf[id] = true;
            continue;
        }
        let c = b.first as usize;
        let as_node = area * COST_NODE + split(&cost, c, 4).0;
        // Only a subtree that fits may be a leaf, whatever the costs: on a mesh whose boxes
        // have areas beyond f32's range both costs are +∞.
        leaf[id] = fits && as_leaf <= as_node;
        let one = as_leaf.min(as_node);
        cost[id][1] = one;
        for k in 2..=4 {
            let (open, k1) = split(&cost, c, k);
            if open < one {
                cost[id][k] = open;
                how[id][k] = k1 as u8;
            } else {
                cost[id][k] = one;
            }
        }
    }
    // The lanes that cover binary node id with at most k lanes.
    fn lanes(id: usize, k: usize, how: &[[u8; 5]], pairs: &[Pair], out: &mut Vec<usize>) {
        let k1 = how[id][k] as usize;
        if k1 == 0 {
            out.push(id);
        } else {
            let c = pairs[id / 2].0[id % 2].first as usize;
            lanes(2 * c, k1, how, pairs, out);
            lanes(2 * c + 1, k - k1, how, pairs, out);
        }
    }
    let mut todo = vec![(0_usize, 0_usize)];
    while let Some((id, at)) = todo.pop() {
        let mut ids = Vec::with_capacity(4);
        if leaf[id] {
            ids.push(id); // the root alone is a leaf
        } else {
            let c = node(id).first as usize;
            let k1 = split(&cost, c, 4).1;
            lanes(2 * c, k1, &how, pairs, &mut ids);
            lanes(2 * c + 1, 4 - k1, &how, pairs, &mut ids);
        }
        let mut bx = [[f32::INFINITY; 4]; 6];
        let mut out = EMPTY_NODE4;
        for (i, &l) in ids.iter().enumerate() {
            let b = node(l);
            for a in 0..3 {
                bx[a][i] = b.min[a];
                bx[3 + a][i] = b.max[a];
            }
            out.valid |= 1 << i;
            if leaf[l] {
                let (first, count) = range(b);
                out.leaves |= 1 << i;
                out.link[i] = first << LINK_BITS | count;
            } else {
                out.link[i] = (nodes.len() as u32) << LINK_BITS;
                todo.push((l, nodes.len()));
                nodes.push(EMPTY_NODE4);
            }
        }
        [
            out.min_x, out.min_y, out.min_z, out.max_x, out.max_y, out.max_z,
        ] = bx.map(f32x4::new);
        nodes[at] = out;
    }
    nodes
}

/// Relinks the leaf lanes of `nodes` (`first << LINK_BITS | count`) to the packet lanes
/// that hold those triangles (`at[t]`: packet × 4 + lane of leaf-order triangle t; a
/// leaf's triangles sit in consecutive lanes of one packet).
pub(super) fn relink(nodes: &mut [Node4], at: &[u32]) {
    for node in nodes {
        for i in 0..4 {
            if node.leaves & (1 << i) != 0 {
                let link = node.link[i];
                let (first, count) = (link >> LINK_BITS, link & LINK_LANES);
                let a = at[first as usize];
                node.link[i] = (a >> 2) << LINK_BITS | ((1 << count) - 1) << (a & 3);
            }
        }
    }
}

/// Packs the leaves of the nodes into [`Leaf`] packets (in node order; the leaves of one
/// node first fit, in lane order, into the packets opened for that node) and relinks each
/// leaf lane by its packet and lanes. The order of the triangles within a leaf is kept.
pub(super) fn leaves(
    nodes: &mut [Node4],
    tris: &[[f32; 9]],
    normals: &[Vec3],
    ids: &[u32],
) -> (Vec<Leaf>, Vec<[u32; 4]>, Vec<u32>) {
    let mut leaves = Vec::new();
    let mut leaf_ids = Vec::new();
    let mut at = vec![0; tris.len()];
    for node in nodes {
        // The packets opened for this node: (index, lanes used).
        let mut open: Vec<(usize, u32)> = Vec::with_capacity(4);
        for i in 0..4 {
            let link = node.link[i];
            let count = link & LINK_LANES;
            if node.valid & (1 << i) == 0 || count == 0 {
                continue;
            }
            let first = link >> LINK_BITS;
            let slot = match open.iter_mut().find(|(_, used)| *used + count <= 4) {
                Some(slot) => slot,
                None => {
                    open.push((leaves.len(), 0));
                    leaves.push(EMPTY_LEAF);
                    leaf_ids.push([0; 4]);
                    open.last_mut().expect("just pushed")
                }
            };
            let (p, used) = *slot;
            slot.1 += count;
            let leaf = &mut leaves[p];
            let mut v = leaf.v.map(f32x4::to_array);
            let mut n = leaf.n.map(f32x4::to_array);
            for k in 0..count {
                let t = (first + k) as usize;
                let lane = (used + k) as usize;
                for c in 0..9 {
                    v[c][lane] = tris[t][c];
                }
                for c in 0..3 {
                    n[c][lane] = normals[t][c];
                }
                leaf_ids[p][lane] = ids[t];
                at[t] = (p as u32) << 2 | lane as u32;
            }
            leaf.v = v.map(f32x4::new);
            leaf.n = n.map(f32x4::new);
            node.link[i] = (p as u32) << LINK_BITS | ((1 << count) - 1) << used;
        }
    }
    (leaves, leaf_ids, at)
}
