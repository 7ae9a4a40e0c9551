//! The URDF's XML → urdf-rs's data model, read with roxmltree in one pass.
//!
//! urdf-rs 0.10's own reader parses the text with one XML parser, sorts the elements,
//! prints the tree back to a string and parses that with a second one (serde-xml-rs),
//! recursing once per nesting level on the way: 21 M instructions for the bundled
//! Panda's 29 kB, a tenth of a whole `pgsel rank` of scene (a). roxmltree builds its
//! tree without recursion (so no thread with a large stack is needed for deep
//! nesting), bounds entity expansion itself, and this module walks the few elements a
//! URDF defines. The result is urdf-rs's [`urdf_rs::Robot`], read as urdf-rs reads it
//! (the same defaults, the same URDF-version rules: `quat_xyzw` from 1.1, the limit
//! defaults and checks of 1.2, positive geometry sizes from 1.2), with two differences,
//! both stricter: a number that does not parse is an error (urdf-rs skips the word and
//! only counts what is left), and an element given twice where URDF allows one (two
//! `<origin>`s in a joint) is an error naming it. Elements URDF does not define are
//! ignored, as urdf-rs and urdfdom do.

use crate::error::{Error, Result};

type Node<'a, 'i> = roxmltree::Node<'a, 'i>;

struct Reader<'a> {
    origin: &'a str,
    doc: &'a roxmltree::Document<'a>,
    /// URDF version (major, minor); 1.0 when absent or malformed, as urdfdom.
    version: (u32, u32),
}

const V1_1: (u32, u32) = (1, 1);
const V1_2: (u32, u32) = (1, 2);

/// Parse a URDF document. `origin` names it in errors.
pub(super) fn read(text: &str, origin: &str) -> Result<urdf_rs::Robot> {
    let options = roxmltree::ParsingOptions {
        // A document type declaration without entities is harmless (scan.rs refuses
        // `<!ENTITY`); roxmltree bounds expansion besides.
        allow_dtd: true,
        ..roxmltree::ParsingOptions::default()
    };
    let doc =
        roxmltree::Document::parse_with_options(text, options).map_err(|e| Error::UrdfParse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
    let root = doc.root_element();
    let mut r = Reader {
        origin,
        doc: &doc,
        version: (1, 0),
    };
    if root.tag_name().name() != "robot" {
        return Err(r.err(
            root,
            "document",
            format!(
                "the root element is <{}>, not <robot>",
                root.tag_name().name()
            ),
        ));
    }
    r.version = root
        .attribute("version")
        .and_then(|v| {
            let (major, minor) = v.trim().split_once('.')?;
            Some((major.parse().ok()?, minor.parse().ok()?))
        })
        .unwrap_or((1, 0));
    let mut robot = urdf_rs::Robot {
        name: root.attribute("name").unwrap_or_default().to_string(),
        version: root.attribute("version").map(str::to_string),
        links: Vec::new(),
        joints: Vec::new(),
        materials: Vec::new(),
    };
    for child in root.children().filter(Node::is_element) {
        match child.tag_name().name() {
            "link" => robot.links.push(r.link(child)?),
            "joint" => robot.joints.push(r.joint(child)?),
            "material" => robot.materials.push(r.material(child, "robot <material>")?),
            _ => {}
        }
    }
    Ok(robot)
}

impl Reader<'_> {
    /// An error at `node`: its line, the element as the other URDF errors name it.
    fn err(&self, node: Node, element: &str, message: impl std::fmt::Display) -> Error {
        let pos = self.doc.text_pos_at(node.range().start);
        Error::Urdf {
            origin: self.origin.to_string(),
            element: element.to_string(),
            message: format!("line {}: {message}", pos.row),
        }
    }

    /// The one child element named `name`, if any; a second one is an error.
    fn single<'a, 'i>(
        &self,
        node: Node<'a, 'i>,
        name: &str,
        element: &str,
    ) -> Result<Option<Node<'a, 'i>>> {
        let mut found = None;
        for c in node.children().filter(|c| c.tag_name().name() == name) {
            if found.is_some() {
                return Err(self.err(c, element, format!("more than one <{name}>")));
            }
            found = Some(c);
        }
        Ok(found)
    }

    fn required<'a, 'i>(
        &self,
        node: Node<'a, 'i>,
        name: &str,
        element: &str,
    ) -> Result<Node<'a, 'i>> {
        self.single(node, name, element)?
            .ok_or_else(|| self.err(node, element, format!("missing <{name}>")))
    }

    fn attr<'a>(&self, node: Node<'a, '_>, name: &str, element: &str) -> Result<&'a str> {
        node.attribute(name).ok_or_else(|| {
            self.err(
                node,
                element,
                format!("<{}> needs the attribute {name}", node.tag_name().name()),
            )
        })
    }

    /// `N` numbers separated by white space.
    fn numbers<const N: usize>(
        &self,
        node: Node,
        name: &str,
        text: &str,
        element: &str,
    ) -> Result<[f64; N]> {
        let mut out = [0.0; N];
        let mut count = 0;
        for word in text.split_whitespace() {
            let v: f64 = word.parse().map_err(|_| {
                self.err(
                    node,
                    element,
                    format!(
                        "<{} {name}>: '{word}' is not a number",
                        node.tag_name().name()
                    ),
                )
            })?;
            if count < N {
                out[count] = v;
            }
            count += 1;
        }
        if count != N {
            return Err(self.err(
                node,
                element,
                format!(
                    "<{} {name}=\"{text}\">: {N} numbers expected, found {count}",
                    node.tag_name().name()
                ),
            ));
        }
        Ok(out)
    }

    fn number(&self, node: Node, name: &str, element: &str) -> Result<f64> {
        let text = self.attr(node, name, element)?;
        self.numbers::<1>(node, name, text, element).map(|[v]| v)
    }

    fn opt_number(&self, node: Node, name: &str, element: &str) -> Result<Option<f64>> {
        node.attribute(name)
            .map(|text| self.numbers::<1>(node, name, text, element).map(|[v]| v))
            .transpose()
    }

    fn vec3(&self, node: Node, name: &str, element: &str) -> Result<urdf_rs::Vec3> {
        let text = self.attr(node, name, element)?;
        self.numbers::<3>(node, name, text, element)
            .map(urdf_rs::Vec3)
    }

    /// `<origin xyz rpy>` (or `quat_xyzw` from URDF 1.1), identity when absent.
    fn pose(&self, parent: Node, element: &str) -> Result<urdf_rs::Pose> {
        let Some(o) = self.single(parent, "origin", element)? else {
            return Ok(urdf_rs::Pose::default());
        };
        let get = |name: &str| -> Result<urdf_rs::Vec3> {
            match o.attribute(name) {
                Some(text) => self.numbers::<3>(o, name, text, element).map(urdf_rs::Vec3),
                None => Ok(urdf_rs::Vec3::default()),
            }
        };
        let mut pose = urdf_rs::Pose {
            xyz: get("xyz")?,
            rpy: get("rpy")?,
        };
        if let Some(text) = o.attribute("quat_xyzw") {
            if self.version >= V1_1 {
                if o.attribute("rpy").is_some() {
                    return Err(self.err(
                        o,
                        element,
                        "<origin> has both rpy and quat_xyzw; give one of them",
                    ));
                }
                let q = self.numbers::<4>(o, "quat_xyzw", text, element)?;
                pose.rpy = urdf_rs::Vec3(quaternion_to_rpy(q));
            }
        }
        Ok(pose)
    }

    fn link(&self, node: Node) -> Result<urdf_rs::Link> {
        let name = self.attr(node, "name", "robot <link>")?.to_string();
        let el = format!("link '{name}'");
        let inertial = match self.single(node, "inertial", &el)? {
            None => urdf_rs::Inertial::default(),
            Some(i) => {
                let el = format!("{el} <inertial>");
                let mass = self.required(i, "mass", &el)?;
                let t = self.required(i, "inertia", &el)?;
                urdf_rs::Inertial {
                    origin: self.pose(i, &el)?,
                    mass: urdf_rs::Mass {
                        value: self.number(mass, "value", &el)?,
                    },
                    inertia: urdf_rs::Inertia {
                        ixx: self.number(t, "ixx", &el)?,
                        ixy: self.number(t, "ixy", &el)?,
                        ixz: self.number(t, "ixz", &el)?,
                        iyy: self.number(t, "iyy", &el)?,
                        iyz: self.number(t, "iyz", &el)?,
                        izz: self.number(t, "izz", &el)?,
                    },
                }
            }
        };
        let mut visual = Vec::new();
        let mut collision = Vec::new();
        for c in node.children().filter(Node::is_element) {
            match c.tag_name().name() {
                "visual" => {
                    let el = format!("{el} <visual> #{}", visual.len());
                    let material = match self.single(c, "material", &el)? {
                        Some(m) => Some(self.material(m, &el)?),
                        None => None,
                    };
                    visual.push(urdf_rs::Visual {
                        name: c.attribute("name").map(str::to_string),
                        origin: self.pose(c, &el)?,
                        geometry: self.geometry(c, &el)?,
                        material,
                    });
                }
                "collision" => {
                    let el = format!("{el} <collision> #{}", collision.len());
                    collision.push(urdf_rs::Collision {
                        name: c.attribute("name").map(str::to_string),
                        origin: self.pose(c, &el)?,
                        geometry: self.geometry(c, &el)?,
                    });
                }
                _ => {}
            }
        }
        Ok(urdf_rs::Link {
            name,
            inertial,
            visual,
            collision,
        })
    }

    /// `<geometry>` with exactly one shape.
    fn geometry(&self, parent: Node, element: &str) -> Result<urdf_rs::Geometry> {
        let g = self.required(parent, "geometry", element)?;
        let mut shapes = g.children().filter(Node::is_element);
        let Some(s) = shapes.next() else {
            return Err(self.err(g, element, "<geometry> holds no shape"));
        };
        if let Some(extra) = shapes.next() {
            return Err(self.err(
                extra,
                element,
                format!(
                    "<geometry> holds more than one shape (<{}> and <{}>)",
                    s.tag_name().name(),
                    extra.tag_name().name()
                ),
            ));
        }
        let kind = s.tag_name().name();
        let geometry = match kind {
            "box" => urdf_rs::Geometry::Box {
                size: self.vec3(s, "size", element)?,
            },
            "cylinder" => urdf_rs::Geometry::Cylinder {
                radius: self.number(s, "radius", element)?,
                length: self.number(s, "length", element)?,
            },
            "capsule" => urdf_rs::Geometry::Capsule {
                radius: self.number(s, "radius", element)?,
                length: self.number(s, "length", element)?,
            },
            "sphere" => urdf_rs::Geometry::Sphere {
                radius: self.number(s, "radius", element)?,
            },
            "mesh" => urdf_rs::Geometry::Mesh {
                filename: self.attr(s, "filename", element)?.to_string(),
                scale: match s.attribute("scale") {
                    Some(text) => {
                        Some(urdf_rs::Vec3(self.numbers::<3>(s, "scale", text, element)?))
                    }
                    None => None,
                },
            },
            other => {
                return Err(self.err(
                    s,
                    element,
                    format!("unknown shape <{other}> (box, cylinder, capsule, sphere or mesh)"),
                ))
            }
        };
        if self.version >= V1_2 {
            let sizes: Vec<f64> = match &geometry {
                urdf_rs::Geometry::Box { size } => size.0.to_vec(),
                urdf_rs::Geometry::Cylinder { radius, length }
                | urdf_rs::Geometry::Capsule { radius, length } => vec![*radius, *length],
                urdf_rs::Geometry::Sphere { radius } => vec![*radius],
                urdf_rs::Geometry::Mesh { .. } => Vec::new(),
            };
            if !sizes.iter().all(|v| v.is_finite() && *v > 0.0) {
                return Err(self.err(
                    s,
                    element,
                    format!("<{kind}>: URDF 1.2 needs positive finite sizes, got {sizes:?}"),
                ));
            }
        }
        Ok(geometry)
    }

    fn material(&self, node: Node, element: &str) -> Result<urdf_rs::Material> {
        let el = format!("{element} <material>");
        let color = match self.single(node, "color", &el)? {
            Some(c) => {
                let text = self.attr(c, "rgba", &el)?;
                Some(urdf_rs::Color {
                    rgba: urdf_rs::Vec4(self.numbers::<4>(c, "rgba", text, &el)?),
                })
            }
            None => None,
        };
        let texture = match self.single(node, "texture", &el)? {
            Some(t) => Some(urdf_rs::Texture {
                filename: self.attr(t, "filename", &el)?.to_string(),
            }),
            None => None,
        };
        Ok(urdf_rs::Material {
            name: node.attribute("name").unwrap_or_default().to_string(),
            color,
            texture,
        })
    }

    fn joint(&self, node: Node) -> Result<urdf_rs::Joint> {
        let name = self.attr(node, "name", "robot <joint>")?.to_string();
        let el = format!("joint '{name}'");
        let joint_type = match self.attr(node, "type", &el)? {
            "revolute" => urdf_rs::JointType::Revolute,
            "continuous" => urdf_rs::JointType::Continuous,
            "prismatic" => urdf_rs::JointType::Prismatic,
            "fixed" => urdf_rs::JointType::Fixed,
            "floating" => urdf_rs::JointType::Floating,
            "planar" => urdf_rs::JointType::Planar,
            "spherical" => urdf_rs::JointType::Spherical,
            other => {
                return Err(self.err(
                    node,
                    &el,
                    format!(
                        "unknown joint type '{other}' (revolute, continuous, prismatic, \
                         fixed, floating, planar or spherical)"
                    ),
                ))
            }
        };
        let link_of = |tag: &str| -> Result<urdf_rs::LinkName> {
            let n = self.required(node, tag, &el)?;
            Ok(urdf_rs::LinkName {
                link: self.attr(n, "link", &el)?.to_string(),
            })
        };
        let axis = match self.single(node, "axis", &el)? {
            Some(a) => urdf_rs::Axis {
                xyz: self.vec3(a, "xyz", &format!("{el} <axis>"))?,
            },
            None => urdf_rs::Axis::default(),
        };
        let limit = match self.single(node, "limit", &el)? {
            Some(l) => self.limit(l, &format!("{el} <limit>"))?,
            None => urdf_rs::JointLimit::default(),
        };
        let calibration = match self.single(node, "calibration", &el)? {
            Some(c) => Some(urdf_rs::Calibration {
                rising: self.opt_number(c, "rising", &el)?,
                falling: self.opt_number(c, "falling", &el)?,
            }),
            None => None,
        };
        let dynamics = match self.single(node, "dynamics", &el)? {
            Some(d) => Some(urdf_rs::Dynamics {
                damping: self.opt_number(d, "damping", &el)?.unwrap_or(0.0),
                friction: self.opt_number(d, "friction", &el)?.unwrap_or(0.0),
            }),
            None => None,
        };
        let mimic = match self.single(node, "mimic", &el)? {
            Some(m) => Some(urdf_rs::Mimic {
                joint: self.attr(m, "joint", &el)?.to_string(),
                multiplier: self.opt_number(m, "multiplier", &el)?,
                offset: self.opt_number(m, "offset", &el)?,
            }),
            None => None,
        };
        let safety_controller = match self.single(node, "safety_controller", &el)? {
            Some(s) => Some(urdf_rs::SafetyController {
                soft_lower_limit: self.opt_number(s, "soft_lower_limit", &el)?.unwrap_or(0.0),
                soft_upper_limit: self.opt_number(s, "soft_upper_limit", &el)?.unwrap_or(0.0),
                k_position: self.opt_number(s, "k_position", &el)?.unwrap_or(0.0),
                k_velocity: self.number(s, "k_velocity", &el)?,
            }),
            None => None,
        };
        Ok(urdf_rs::Joint {
            origin: self.pose(node, &el)?,
            parent: link_of("parent")?,
            child: link_of("child")?,
            name,
            joint_type,
            axis,
            limit,
            calibration,
            dynamics,
            mimic,
            safety_controller,
        })
    }

    /// `<limit>` by the URDF version's rules: before 1.2 `lower`, `upper` and `effort`
    /// default to 0, `velocity` is required and `acceleration`, `deceleration` and
    /// `jerk` are ignored (infinite); from 1.2 an omitted limit is no limit, a negative
    /// one or `upper < lower` an error, and `deceleration` defaults to `acceleration`.
    fn limit(&self, l: Node, el: &str) -> Result<urdf_rs::JointLimit> {
        let n = |name: &str| self.opt_number(l, name, el);
        if self.version < V1_2 {
            return Ok(urdf_rs::JointLimit {
                lower: n("lower")?.unwrap_or(0.0),
                upper: n("upper")?.unwrap_or(0.0),
                effort: n("effort")?.unwrap_or(0.0),
                velocity: self.number(l, "velocity", el)?,
                ..urdf_rs::JointLimit::default()
            });
        }
        let get = |name: &str, default: f64| -> Result<f64> {
            match n(name)? {
                Some(v) if v.is_nan() => Err(self.err(l, el, format!("{name} is NaN"))),
                Some(v) => Ok(v),
                None => Ok(default),
            }
        };
        let lower = get("lower", f64::NEG_INFINITY)?;
        let upper = get("upper", f64::INFINITY)?;
        let effort = get("effort", f64::INFINITY)?;
        let velocity = get("velocity", f64::INFINITY)?;
        let acceleration = get("acceleration", f64::INFINITY)?;
        let deceleration = get("deceleration", acceleration)?;
        let jerk = get("jerk", f64::INFINITY)?;
        if upper < lower {
            return Err(self.err(
                l,
                el,
                format!("upper limit {upper} is smaller than lower limit {lower}"),
            ));
        }
        for (name, v) in [
            ("effort", effort),
            ("velocity", velocity),
            ("acceleration", acceleration),
            ("deceleration", deceleration),
            ("jerk", jerk),
        ] {
            if v < 0.0 {
                return Err(self.err(l, el, format!("{name} {v} is negative")));
            }
        }
        Ok(urdf_rs::JointLimit {
            lower,
            upper,
            effort,
            velocity,
            acceleration,
            deceleration,
            jerk,
        })
    }
}

/// A quaternion `[x, y, z, w]` to roll, pitch and yaw, as urdfdom_headers'
/// `urdf::Rotation::getRPY` (and urdf-rs) compute it: normalised first (zero → identity),
/// the poles where the pitch's sine reaches ±0.99999 handled apart.
fn quaternion_to_rpy([x, y, z, w]: [f64; 4]) -> [f64; 3] {
    let norm = (x * x + y * y + z * z + w * w).sqrt();
    let [x, y, z, w] = if norm > 0.0 {
        [x / norm, y / norm, z / norm, w / norm]
    } else {
        [0.0, 0.0, 0.0, 1.0]
    };
    let sin_pitch = -2.0 * (x * z - w * y);
    if sin_pitch <= -0.99999 {
        [0.0, -std::f64::consts::FRAC_PI_2, 2.0 * x.atan2(-y)]
    } else if sin_pitch >= 0.99999 {
        [0.0, std::f64::consts::FRAC_PI_2, 2.0 * (-x).atan2(y)]
    } else {
        let (sqx, sqy, sqz, sqw) = (x * x, y * y, z * z, w * w);
        [
            (2.0 * (y * z + w * x)).atan2(sqw - sqx - sqy + sqz),
            sin_pitch.asin(),
            (2.0 * (x * y + w * z)).atan2(sqw + sqx - sqy - sqz),
        ]
    }
}

#[cfg(test)]
#[path = "xml_tests.rs"]
mod tests;
