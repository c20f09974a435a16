//! Planar polygon predicates used to validate and query polygon terrain maps.

/// A point [x, y] [m].
pub(crate) type Point = [f64; 2];

/// Twice the signed area (positive when counter-clockwise) [m²].
pub(crate) fn signed_area2(vertices: &[Point]) -> f64 {
    let n = vertices.len();
    (0..n)
        .map(|i| {
            let [x0, y0] = vertices[i];
            let [x1, y1] = vertices[(i + 1) % n];
            x0 * y1 - x1 * y0
        })
        .sum()
}

/// Cross product of (b − a) × (c − a): > 0 when c is left of a→b.
fn orient(a: Point, b: Point, c: Point) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// True when segments p1p2 and q1q2 cross at a single point interior to both.
pub(crate) fn segments_cross(p1: Point, p2: Point, q1: Point, q2: Point) -> bool {
    let d1 = orient(q1, q2, p1);
    let d2 = orient(q1, q2, p2);
    let d3 = orient(p1, p2, q1);
    let d4 = orient(p1, p2, q2);
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// True when c lies on the closed segment ab.
fn on_segment(a: Point, b: Point, c: Point) -> bool {
    orient(a, b, c) == 0.0
        && c[0] >= a[0].min(b[0])
        && c[0] <= a[0].max(b[0])
        && c[1] >= a[1].min(b[1])
        && c[1] <= a[1].max(b[1])
}

/// True when the closed segments touch or cross anywhere.
pub(crate) fn segments_touch(p1: Point, p2: Point, q1: Point, q2: Point) -> bool {
    segments_cross(p1, p2, q1, q2)
        || on_segment(q1, q2, p1)
        || on_segment(q1, q2, p2)
        || on_segment(p1, p2, q1)
        || on_segment(p1, p2, q2)
}

/// Point-in-polygon by ray casting (crossing number): boundary points count as inside
/// on the lower/left edges and outside on the upper/right ones, so adjacent polygons
/// sharing an edge never both claim a point.
pub(crate) fn contains(vertices: &[Point], p: Point) -> bool {
    let n = vertices.len();
    if n < 3 {
        return false; // unvalidated maps: a degenerate polygon contains nothing
    }
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let [xi, yi] = vertices[i];
        let [xj, yj] = vertices[j];
        if (yi > p[1]) != (yj > p[1]) {
            let x_cross = xj + (p[1] - yj) * (xi - xj) / (yi - yj);
            if p[0] < x_cross {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// True when p is inside the polygon and on none of its edges.
fn strictly_inside(vertices: &[Point], p: Point) -> bool {
    let n = vertices.len();
    let on_boundary = (0..n).any(|i| on_segment(vertices[i], vertices[(i + 1) % n], p));
    !on_boundary && contains(vertices, p)
}

/// True when no two non-adjacent edges touch (the polygon is simple).
pub(crate) fn is_simple(vertices: &[Point]) -> bool {
    let n = vertices.len();
    for i in 0..n {
        for j in (i + 1)..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                continue;
            }
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            let (c, d) = (vertices[j], vertices[(j + 1) % n]);
            if segments_touch(a, b, c, d) {
                return false;
            }
        }
    }
    true
}

/// Probe points just inside the polygon: vertices and edge midpoints nudged along the
/// inward normal by a small fraction of the edge length.
fn interior_probes(vertices: &[Point]) -> Vec<Point> {
    const NUDGE: f64 = 1e-6;
    let n = vertices.len();
    let ccw = signed_area2(vertices) > 0.0;
    let mut probes = Vec::with_capacity(2 * n);
    for i in 0..n {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        // Left normal of a→b points inward for a counter-clockwise polygon.
        let (nx, ny) = if ccw { (-dy, dx) } else { (dy, -dx) };
        let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        probes.push([mid[0] + NUDGE * nx, mid[1] + NUDGE * ny]);
        probes.push(a);
    }
    probes
}

/// True when the interiors of two simple polygons intersect (sharing edges or
/// touching at points is not overlap).
///
/// Either some edges cross properly, or (with no crossing) one polygon has a vertex or
/// an interior probe strictly inside the other; this covers nesting and coincidence.
pub(crate) fn overlaps(a: &[Point], b: &[Point]) -> bool {
    let (na, nb) = (a.len(), b.len());
    for i in 0..na {
        for j in 0..nb {
            if segments_cross(a[i], a[(i + 1) % na], b[j], b[(j + 1) % nb]) {
                return true;
            }
        }
    }
    let a_in_b = interior_probes(a)
        .into_iter()
        .any(|p| strictly_inside(b, p));
    let b_in_a = interior_probes(b)
        .into_iter()
        .any(|p| strictly_inside(a, p));
    a_in_b || b_in_a
}
