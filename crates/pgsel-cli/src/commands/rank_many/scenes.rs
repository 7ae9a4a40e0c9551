//! The scenes of `pgsel rank-many`, enumerated lazily: files as given, directories walked
//! (sorted, one directory listed at a time), glob patterns expanded as they are matched,
//! list files read a line at a time. Nothing holds the whole list, so a batch of a
//! million scenes costs no more memory to enumerate than one of ten.
use std::collections::VecDeque;
use std::io::BufRead;
use std::path::{Path, PathBuf};

/// One item of the enumeration: a scene path, or a problem with an argument (an
/// unreadable directory or list file, a bad pattern), reported as an error line.
#[derive(Debug)]
pub enum Item {
    /// A scene file to rank.
    Scene(PathBuf),
    /// What went wrong with this argument (the path, the message).
    Problem(PathBuf, String),
}

/// The extensions a directory walk takes as scenes.
const SCENE_EXTENSIONS: [&str; 3] = ["yaml", "yml", "json"];

fn is_scene_file(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| SCENE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// True when `s` holds glob metacharacters (and is not an existing path).
fn is_pattern(s: &str) -> bool {
    s.contains(['*', '?', '[']) && !Path::new(s).exists()
}

/// Where one argument is in its expansion.
enum Source {
    /// Directories still to list (depth first, sorted) and the files of the one listed.
    Walk {
        dirs: Vec<PathBuf>,
        files: VecDeque<PathBuf>,
    },
    /// A glob's matches.
    Glob(String, glob::Paths, bool),
    /// A list file's lines (paths relative to the current directory).
    List(PathBuf, std::io::Lines<std::io::BufReader<std::fs::File>>),
}

/// The scenes of the arguments, in argument order.
pub struct Scenes {
    args: VecDeque<String>,
    current: Option<Source>,
    /// Patterns that matched nothing, for a warning.
    pub unmatched: Vec<String>,
}

impl Scenes {
    /// The enumeration of `args`.
    pub fn new(args: &[String]) -> Self {
        Self {
            args: args.iter().cloned().collect(),
            current: None,
            unmatched: Vec::new(),
        }
    }

    /// Start on the next argument; an item when the argument is one itself.
    fn open(&mut self, arg: String) -> Option<Item> {
        if let Some(list) = arg.strip_prefix('@') {
            let path = PathBuf::from(list);
            return match std::fs::File::open(&path) {
                Ok(f) => {
                    self.current = Some(Source::List(path, std::io::BufReader::new(f).lines()));
                    None
                }
                Err(e) => Some(Item::Problem(path, format!("cannot read the list: {e}"))),
            };
        }
        if is_pattern(&arg) {
            return match glob::glob(&arg) {
                Ok(paths) => {
                    self.current = Some(Source::Glob(arg, paths, false));
                    None
                }
                Err(e) => Some(Item::Problem(
                    PathBuf::from(&arg),
                    format!("not a valid pattern: {e}"),
                )),
            };
        }
        let path = PathBuf::from(&arg);
        if path.is_dir() {
            self.current = Some(Source::Walk {
                dirs: vec![path],
                files: VecDeque::new(),
            });
            return None;
        }
        // A file, or a path that is not there: `rank` says which (an error line).
        Some(Item::Scene(path))
    }
}

impl Iterator for Scenes {
    type Item = Item;

    fn next(&mut self) -> Option<Item> {
        loop {
            match &mut self.current {
                None => {
                    let arg = self.args.pop_front()?;
                    if let Some(item) = self.open(arg) {
                        return Some(item);
                    }
                }
                Some(Source::Walk { dirs, files }) => {
                    if let Some(f) = files.pop_front() {
                        return Some(Item::Scene(f));
                    }
                    let Some(dir) = dirs.pop() else {
                        self.current = None;
                        continue;
                    };
                    match list_dir(&dir) {
                        Ok((sub, found)) => {
                            // Depth first in name order: the last pushed is listed next.
                            dirs.extend(sub.into_iter().rev());
                            *files = found.into();
                        }
                        Err(e) => return Some(Item::Problem(dir, e)),
                    }
                }
                Some(Source::Glob(pattern, paths, any)) => match paths.next() {
                    Some(Ok(p)) => {
                        *any = true;
                        if p.is_file() {
                            return Some(Item::Scene(p));
                        }
                    }
                    Some(Err(e)) => {
                        return Some(Item::Problem(e.path().to_path_buf(), e.to_string()))
                    }
                    None => {
                        if !*any {
                            self.unmatched.push(pattern.clone());
                        }
                        self.current = None;
                    }
                },
                Some(Source::List(list, lines)) => match lines.next() {
                    Some(Ok(line)) => {
                        let line = line.trim();
                        if !line.is_empty() && !line.starts_with('#') {
                            return Some(Item::Scene(PathBuf::from(line)));
                        }
                    }
                    Some(Err(e)) => {
                        let list = list.clone();
                        self.current = None;
                        return Some(Item::Problem(list, format!("cannot read the list: {e}")));
                    }
                    None => self.current = None,
                },
            }
        }
    }
}

/// The sub-directories and scene files of `dir`, each sorted by name.
fn list_dir(dir: &Path) -> Result<(Vec<PathBuf>, Vec<PathBuf>), String> {
    let mut subs = Vec::new();
    let mut files = Vec::new();
    let entries = std::fs::read_dir(dir).map_err(|e| format!("cannot list the directory: {e}"))?;
    for e in entries {
        let e = e.map_err(|e| format!("cannot list the directory: {e}"))?;
        let p = e.path();
        // Symbolic links are followed (a link to a directory is walked).
        if p.is_dir() {
            subs.push(p);
        } else if is_scene_file(&p) {
            files.push(p);
        }
    }
    subs.sort();
    files.sort();
    Ok((subs, files))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn walks_directories_sorted_and_reads_lists() {
        let d = std::env::temp_dir().join(format!("pgsel-scenes-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("b")).unwrap();
        std::fs::create_dir_all(d.join("a")).unwrap();
        for f in ["b/2.yaml", "a/1.json", "a/0.yml", "z.yaml", "notes.txt"] {
            std::fs::write(d.join(f), "").unwrap();
        }
        let list = d.join("list.txt");
        std::fs::write(&list, "# comment\n\nx.yaml\n  y.yaml  \n").unwrap();
        let args = vec![
            d.display().to_string(),
            format!("@{}", list.display()),
            format!("{}/a/*.y*ml", d.display()),
            format!("{}/nothing/*.yaml", d.display()),
        ];
        let mut s = Scenes::new(&args);
        let got: Vec<String> = s
            .by_ref()
            .map(|i| match i {
                Item::Scene(p) => p
                    .strip_prefix(&d)
                    .map_or(p.clone(), Path::to_path_buf)
                    .display()
                    .to_string(),
                Item::Problem(p, m) => format!("problem {} {m}", p.display()),
            })
            .collect();
        assert_eq!(
            got,
            ["z.yaml", "a/0.yml", "a/1.json", "b/2.yaml", "x.yaml", "y.yaml", "a/0.yml"]
        );
        assert_eq!(s.unmatched.len(), 1);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
