//! Mesh checks: volume against the exact liquid volume, det J_0 > 0 at every quadrature point,
//! shared nodes (C¹ across faces).

use super::*;
use crate::element::brick::BrickElement;

fn tank(head: f64) -> TankParameters {
    TankParameters { radius: 1.4, cylinder_length: 12.0, head_depth: head }
}

#[test]
fn mesh_volume_matches_the_exact_liquid_volume() {
    for head in [0.0, 0.5] {
        for counts in [[1, 1, 1], [2, 2, 2], [4, 4, 3]] {
            let mesh = LiquidMesh::new(
                &tank(head),
                1.4,
                &MeshParameters { nx: counts[0], ny: counts[1], nz: counts[2] },
            );
            let v = mesh.reference_volume();
            let exact = exact_liquid_volume(&tank(head), 1.4);
            let err = (v - exact) / exact;
            eprintln!("a = {head}, mesh {counts:?}: volume error {err:e}");
            assert!(
                err.abs() < 5e-3 || counts == [1, 1, 1],
                "a = {head}, mesh {counts:?}: volume error {err:e}"
            );
        }
    }
}

#[test]
fn every_quadrature_point_has_positive_det_j0() {
    for head in [0.0, 0.13, 0.7] {
        for h_over_d in [0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.95] {
            for counts in [[1, 1, 1], [1, 2, 2], [3, 4, 4], [2, 8, 6]] {
                let mesh = LiquidMesh::new(
                    &tank(head),
                    h_over_d * 2.8,
                    &MeshParameters { nx: counts[0], ny: counts[1], nz: counts[2] },
                );
                for (e, el) in mesh.elements.iter().enumerate() {
                    let built =
                        BrickElement::new(el.nodes, el.size, &mesh.element_reference(e), 4, true);
                    assert!(
                        built.is_ok(),
                        "a {head} h/D {h_over_d} mesh {counts:?} element {e}: {built:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn neighbours_share_nodes() {
    let mesh = LiquidMesh::new(&tank(0.0), 1.4, &MeshParameters { nx: 2, ny: 3, nz: 2 });
    assert_eq!(mesh.node_count(), 3 * 4 * 3);
    // element (0,0,0) and (1,0,0) share their x-face: nodes 2,3,6,7 of the first are 1,4,5,8
    let a = &mesh.elements[0];
    let b = mesh.elements.iter().find(|e| e.index == [1, 0, 0]).unwrap();
    assert_eq!(
        [a.nodes[1], a.nodes[2], a.nodes[5], a.nodes[6]],
        [b.nodes[0], b.nodes[3], b.nodes[4], b.nodes[7]]
    );
    assert_eq!(mesh.boundary_faces().len(), 2 * (3 * 2 + 2 * 2 + 2 * 3));
}
