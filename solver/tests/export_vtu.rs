//! The `.vtu`/`.pvd` writer: the files parse as XML and hold as many points, cells, connectivity
//! entries and field tuples as the mesh has nodes and hexahedra; a complex shape gives the real and
//! imaginary fields; the collection lists every file with its frequency.

use faer::c64;
use quick_xml::events::Event;
use quick_xml::Reader;
use std::collections::BTreeMap;
use wheelrail_solver::export::write_mode_shapes;
use wheelrail_solver::system::{MeshInfo, Part};

/// Two unit cubes sharing a face: 12 nodes, 2 hexahedra, one grounded node.
fn two_cubes() -> MeshInfo {
    let mut nodes = Vec::new();
    for x in 0..3 {
        for (y, z) in [(0, 0), (1, 0), (1, 1), (0, 1)] {
            nodes.push([f64::from(x), f64::from(y), f64::from(z)]);
        }
    }
    // Node order of the C3D8 face ζ = −1 is (x,y) counter-clockwise; here the cubes are built
    // along x, so take faces x = const as ζ faces.
    let hex = |i: usize| std::array::from_fn(|a| if a < 4 { 4 * i + a } else { 4 * (i + 1) + a - 4 });
    let mut node_dofs: Vec<[Option<usize>; 3]> =
        (0..12).map(|i| [0, 1, 2].map(|c| Some(3 * i + c))).collect();
    node_dofs[0] = [None; 3];
    MeshInfo {
        node_part: vec![Part::Rail; 12],
        nodes,
        node_dofs,
        hexes: vec![hex(0), hex(1)],
        hex_part: vec![Part::Rail, Part::Sleeper(0)],
        springs: Vec::new(),
    }
}

/// Every element with its attributes, in document order.
type Elements = Vec<(String, BTreeMap<String, String>)>;

/// (element name → attributes, numbers of every DataArray by Name; the unnamed one is "points").
fn parse(path: &std::path::Path) -> (Elements, BTreeMap<String, Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut reader = Reader::from_str(&text);
    let (mut elems, mut arrays) = (Vec::new(), BTreeMap::new());
    let mut current: Option<String> = None;
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                let attrs: BTreeMap<String, String> = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        (
                            String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                            a.unescape_value().unwrap().into_owned(),
                        )
                    })
                    .collect();
                if name == "DataArray" {
                    current = attrs.get("Name").cloned().or(Some("points".into()));
                }
                elems.push((name, attrs));
            }
            Event::Text(t) => {
                if let Some(n) = current.take() {
                    let v = t
                        .unescape()
                        .unwrap()
                        .split_whitespace()
                        .map(|s| s.parse().unwrap())
                        .collect();
                    arrays.insert(n, v);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    (elems, arrays)
}

#[test]
fn vtu_files_have_mesh_counts_and_fields() {
    let mesh = two_cubes();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("vtu_test");
    let n = 36;
    let shapes = vec![
        (
            10.0,
            (0..n)
                .map(|d| c64::new(d as f64, -(d as f64)))
                .collect::<Vec<_>>(),
        ),
        (20.5, vec![c64::new(1.0, 0.0); n]),
    ];
    let files = write_mode_shapes(&dir, "mode", &mesh, &shapes).unwrap();
    assert_eq!(files.len(), 2);
    let (elems, arrays) = parse(&files[0]);
    let piece = &elems.iter().find(|(n, _)| n == "Piece").unwrap().1;
    assert_eq!(piece["NumberOfPoints"], "12");
    assert_eq!(piece["NumberOfCells"], "2");
    assert_eq!(arrays["points"].len(), 3 * 12);
    assert_eq!(arrays["connectivity"].len(), 16);
    assert_eq!(arrays["offsets"], vec![8.0, 16.0]);
    assert_eq!(arrays["types"], vec![12.0, 12.0]);
    assert_eq!(arrays["part"], vec![0.0, 101.0]);
    let (re, im) = (&arrays["displacement_real"], &arrays["displacement_imag"]);
    assert_eq!((re.len(), im.len()), (36, 36));
    // Grounded node 0 writes zeros; node 1 carries DOFs 3..6.
    assert_eq!(&re[0..6], &[0.0, 0.0, 0.0, 3.0, 4.0, 5.0]);
    assert_eq!(&im[3..6], &[-3.0, -4.0, -5.0]);
    let (pvd, _) = parse(&dir.join("mode.pvd"));
    let sets: Vec<_> = pvd
        .iter()
        .filter(|(n, _)| n == "DataSet")
        .map(|(_, a)| a.clone())
        .collect();
    assert_eq!(sets.len(), 2);
    assert_eq!(sets[1]["file"], "mode_002.vtu");
    assert_eq!(sets[1]["timestep"].parse::<f64>().unwrap(), 20.5);
}

#[test]
fn real_shapes_write_one_displacement_field() {
    let mesh = two_cubes();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("vtu_real");
    let files = write_mode_shapes(&dir, "m", &mesh, &[(1.0, vec![1.0; 36])]).unwrap();
    let (_, arrays) = parse(&files[0]);
    assert_eq!(arrays["displacement"].len(), 36);
    assert!(!arrays.contains_key("displacement_real"));
}

#[test]
fn short_shape_is_refused() {
    let err = write_mode_shapes(
        std::path::Path::new("/nonexistent"),
        "m",
        &two_cubes(),
        &[(1.0, vec![0.0; 5])],
    );
    assert!(err.is_err());
}
