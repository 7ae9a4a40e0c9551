//! Output paths that would destroy an input: the check the CLI (`--out`, `--mcap`,
//! `--plot`, `--report`) and Python's `RankResult.write_*` share before writing.
use std::path::Path;

/// Whether two paths name the same file: equal as written, or after following links and
/// making them absolute (paths that do not exist yet are compared as written).
pub fn same_file(x: &Path, y: &Path) -> bool {
    x == y
        || matches!((std::fs::canonicalize(x), std::fs::canonicalize(y)), (Ok(a), Ok(b)) if a == b)
}

/// Refuse outputs that would overwrite an input or each other. `outputs` are
/// `(what, path)`, e.g. `("--out", path)`; `inputs` are `(role, path)` as in a report's
/// `inputs` (`scene`, `urdf`, `grasps`, `mesh`, ...).
///
/// # Errors
/// [`crate::Error::InvalidArgument`] naming the output and the path: "that is the scene
/// file" or "that is the scene's ROLE file; it would be overwritten", or two outputs that
/// name the same file.
pub fn check_outputs(outputs: &[(&str, &Path)], inputs: &[(&str, &Path)]) -> crate::Result<()> {
    for (i, (what, path)) in outputs.iter().enumerate() {
        let refuse = |message: String| crate::Error::InvalidArgument {
            what: format!("{what} {}", path.display()),
            message,
        };
        if let Some((role, _)) = inputs.iter().find(|(_, input)| same_file(path, input)) {
            let whose = if *role == "scene" {
                "the scene file".to_string()
            } else {
                format!("the scene's {role} file")
            };
            return Err(refuse(format!("that is {whose}; it would be overwritten")));
        }
        if let Some((other, _)) = outputs[..i].iter().find(|(_, q)| same_file(path, q)) {
            return Err(refuse(format!("{other} names the same file")));
        }
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn inputs_and_repeated_outputs_are_refused() {
        let dir = std::env::temp_dir().join(format!("pgsel-outputs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let scene = dir.join("scene.yaml");
        let urdf = dir.join("robot.urdf");
        std::fs::write(&scene, "x").unwrap();
        std::fs::write(&urdf, "x").unwrap();
        let inputs = [("scene", scene.as_path()), ("urdf", urdf.as_path())];
        // The same file through another spelling.
        let other = dir.join("sub/../robot.urdf");
        let e = check_outputs(&[("--out", &other)], &inputs).unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("--out") && text.contains("the scene's urdf file"),
            "{text}"
        );
        let e = check_outputs(&[("--plot", &scene)], &inputs).unwrap_err();
        assert!(e.to_string().contains("that is the scene file"), "{e}");
        #[cfg(unix)]
        {
            let link = dir.join("link.yaml");
            std::os::unix::fs::symlink(&scene, &link).unwrap();
            assert!(check_outputs(&[("--out", &link)], &inputs).is_err());
        }
        let a = dir.join("a.json");
        let e = check_outputs(&[("--out", &a), ("--report", &a)], &inputs).unwrap_err();
        assert!(e.to_string().contains("--out names the same file"), "{e}");
        let b = dir.join("b.json");
        check_outputs(&[("--out", &a), ("--report", &b)], &inputs).unwrap();
        assert!(matches!(e.kind(), crate::ErrorKind::Argument));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
