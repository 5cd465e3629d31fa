//! Drops the points of a drawn line that no one could see (Ramer-Douglas-Peucker in
//! pixel space), always keeping its ends and the points the figure marks (tf).

/// Largest distance (px) a dropped point may lie from the simplified line.
pub const TOLERANCE: f64 = 0.2;

/// The points of `line` (pixels) needed to draw it within `tolerance` px: the first,
/// the last, those at the indices in `keep`, and every point farther than `tolerance`
/// from the segment between its kept neighbours.
pub fn simplify(line: &[(f64, f64)], keep: &[usize], tolerance: f64) -> Vec<(f64, f64)> {
    let n = line.len();
    if n <= 2 {
        return line.to_vec();
    }
    let mut kept = vec![false; n];
    kept[0] = true;
    kept[n - 1] = true;
    for &i in keep.iter().filter(|&&i| i < n) {
        kept[i] = true;
    }
    let anchors: Vec<usize> = (0..n).filter(|&i| kept[i]).collect();
    let mut stack: Vec<(usize, usize)> = anchors.windows(2).map(|w| (w[0], w[1])).collect();
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let mut farthest = (a, 0.0);
        for i in a + 1..b {
            let d = distance(line[i], line[a], line[b]);
            if d > farthest.1 {
                farthest = (i, d);
            }
        }
        if farthest.1 > tolerance {
            kept[farthest.0] = true;
            stack.push((a, farthest.0));
            stack.push((farthest.0, b));
        }
    }
    line.iter()
        .zip(kept)
        .filter(|(_, k)| *k)
        .map(|(p, _)| *p)
        .collect()
}

/// Distance from `p` to the segment a-b.
fn distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
    (p.0 - cx).hypot(p.1 - cy)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_lines_keep_their_ends_and_marks() {
        let line: Vec<(f64, f64)> = (0..1000)
            .map(|i| (i as f64, 2.0 * i as f64 + 1.0))
            .collect();
        assert_eq!(simplify(&line, &[], TOLERANCE), vec![line[0], line[999]]);
        assert_eq!(
            simplify(&line, &[500, 5000], TOLERANCE),
            vec![line[0], line[500], line[999]]
        );
    }

    #[test]
    fn every_dropped_point_stays_within_tolerance() {
        let line: Vec<(f64, f64)> = (0..2000)
            .map(|i| (i as f64 * 0.3, 100.0 * (i as f64 * 0.01).sin()))
            .collect();
        let kept = simplify(&line, &[777], TOLERANCE);
        assert!(kept.len() < line.len() / 4, "{} points kept", kept.len());
        assert!(
            kept.contains(&line[777]) && kept.first() == line.first() && kept.last() == line.last()
        );
        for p in &line {
            let nearest = kept
                .windows(2)
                .map(|w| distance(*p, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(nearest <= TOLERANCE + 1e-12, "{p:?} is {nearest} px off");
        }
    }

    #[test]
    fn spikes_and_reversals_survive() {
        let line = [
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, 50.0),
            (1.0, 0.0),
            (2.0, 0.0),
            (0.5, 0.0),
        ];
        let kept = simplify(&line, &[], TOLERANCE);
        assert!(kept.contains(&(1.0, 50.0)), "a spike is kept: {kept:?}");
        assert!(kept.contains(&(2.0, 0.0)), "a reversal is kept: {kept:?}");
        assert_eq!(simplify(&line[..2], &[], TOLERANCE), line[..2].to_vec());
    }
}
