//! The connected parts of a graph: how the LP splits a model into zones and
//! how the controllability test splits an aggregate into blocks.

/// The connected parts of a graph of `n` nodes, as one label per node
/// (labels 0.. in order of first appearance).
pub fn components(n: usize, edges: impl IntoIterator<Item = (usize, usize)>) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (a, b) in edges {
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    let mut label = vec![usize::MAX; n];
    let mut next = 0;
    (0..n)
        .map(|i| {
            let r = root(&mut parent, i);
            if label[r] == usize::MAX {
                label[r] = next;
                next += 1;
            }
            label[r]
        })
        .collect()
}

/// The nodes of each part, in increasing order, the parts by their labels.
pub fn groups(labels: &[usize]) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    for (i, &l) in labels.iter().enumerate() {
        if l == out.len() {
            out.push(Vec::new());
        }
        out[l].push(i);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_join_what_the_edges_join() {
        assert_eq!(components(5, [(0, 3), (4, 1)]), [0, 1, 2, 0, 1]);
        assert_eq!(components(3, []), [0, 1, 2]);
        assert_eq!(groups(&[0, 1, 2, 0, 1]), [vec![0, 3], vec![1, 4], vec![2]]);
    }
}
