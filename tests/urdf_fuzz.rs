//! Seeded mutation fuzzing: `load_str` never panics, whatever the text. Mutations of the shipped and
//! shared URDFs: deleted, duplicated and swapped characters and lines, numbers replaced by NaN, inf
//! or garbage, link names exchanged, markup characters inserted, truncation.

use std::panic::{AssertUnwindSafe, catch_unwind};

use elude::model::robots::{ARM7_URDF, PLANAR_4R_URDF, planar_nr_urdf};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SHARED_ROBOTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/robots");
const ITERATIONS_PER_SOURCE: usize = 1000;

/// The documents to mutate, with their tip link.
fn sources() -> Vec<(String, String, &'static str)> {
    let mut out = vec![
        ("planar_4r.urdf".to_string(), PLANAR_4R_URDF.to_string(), "tip"),
        ("arm7.urdf".to_string(), ARM7_URDF.to_string(), "tool"),
        ("planar_6r".to_string(), planar_nr_urdf(6, 0.3, 0.04), "tip"),
    ];
    for (name, tip) in [
        ("panda.urdf", "panda_hand_tcp"),
        ("ur5.urdf", "tool0"),
        ("kinova_j2s6s200.urdf", "j2s6s200_end_effector"),
    ] {
        let path = std::path::Path::new(SHARED_ROBOTS).join(name);
        match std::fs::read_to_string(&path) {
            Ok(text) => out.push((name.to_string(), text, tip)),
            Err(e) => eprintln!("urdf_fuzz: shared URDF {} not used: {e}", path.display()),
        }
    }
    out
}

/// Ranges `[start, end)` of the number-like tokens of `chars`.
fn numbers(chars: &[char]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        if chars[i].is_ascii_digit()
            || (chars[i] == '-' && chars.get(i + 1).is_some_and(char::is_ascii_digit))
        {
            let s = i;
            i += 1;
            while i < chars.len() && (chars[i].is_ascii_digit() || ".eE+-".contains(chars[i])) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Ranges of the quoted values of `link="..."` attributes.
fn link_refs(text: &str) -> Vec<(usize, usize)> {
    let chars: Vec<char> = text.chars().collect();
    let pat: Vec<char> = "link=\"".chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i + pat.len() <= chars.len() {
        if chars[i..i + pat.len()] == pat[..] {
            let s = i + pat.len();
            if let Some(len) = chars[s..].iter().position(|&c| c == '"') {
                out.push((s, s + len));
            }
            i = s;
        } else {
            i += 1;
        }
    }
    out
}

fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    const REPLACEMENTS: [&str; 12] =
        ["NaN", "nan", "inf", "-inf", "1e400", "-1e-400", "", "abc", "0x10", "1 2", "--1", "0"];
    const INSERTS: [&str; 10] =
        ["<", ">", "\"", "/", "&", "<!--", "/>", "</joint>", "<link name=\"z\"/>", "é"];
    let mut chars: Vec<char> = text.chars().collect();
    let n = chars.len().max(1);
    match rng.random_range(0..10) {
        0 if !chars.is_empty() => {
            let i = rng.random_range(0..chars.len());
            chars.remove(i);
        }
        1 if !chars.is_empty() => {
            let i = rng.random_range(0..chars.len());
            chars.insert(i, chars[i]);
        }
        2 if !chars.is_empty() => {
            let (i, j) = (rng.random_range(0..chars.len()), rng.random_range(0..chars.len()));
            chars.swap(i, j);
        }
        3..=5 => {
            let mut lines: Vec<String> = chars.iter().collect::<String>().lines().map(String::from).collect();
            if !lines.is_empty() {
                let i = rng.random_range(0..lines.len());
                let j = rng.random_range(0..lines.len());
                match rng.random_range(0..3) {
                    0 => {
                        lines.remove(i);
                    }
                    1 => {
                        let l = lines[i].clone();
                        lines.insert(j, l);
                    }
                    _ => lines.swap(i, j),
                }
            }
            chars = lines.join("\n").chars().collect();
        }
        6 | 7 => {
            let nums = numbers(&chars);
            if !nums.is_empty() {
                let (s, e) = nums[rng.random_range(0..nums.len())];
                let r = REPLACEMENTS[rng.random_range(0..REPLACEMENTS.len())];
                chars.splice(s..e, r.chars());
            }
        }
        8 => {
            let s: String = chars.iter().collect();
            let refs = link_refs(&s);
            if refs.len() >= 2 {
                let a = refs[rng.random_range(0..refs.len())];
                let b = refs[rng.random_range(0..refs.len())];
                let name: Vec<char> = chars[b.0..b.1].to_vec();
                chars.splice(a.0..a.1, name);
            }
        }
        _ => {
            if rng.random_bool(0.5) {
                chars.truncate(rng.random_range(0..n));
            } else {
                let i = rng.random_range(0..=chars.len());
                let ins = INSERTS[rng.random_range(0..INSERTS.len())];
                chars.splice(i..i, ins.chars());
            }
        }
    }
    chars.into_iter().collect()
}

/// Loads the text with the default and the given tip and exercises what a loaded chain offers.
fn exercise(text: &str, tip: &str) -> usize {
    let mut loaded = 0;
    for (root, tip) in [(None, None), (None, Some(tip))] {
        if let Ok(chain) = elude::model::urdf::load_str(text, "fuzz.urdf", root, tip, &[]) {
            loaded += 1;
            let q = vec![0.1; chain.dof()];
            let _ = elude::kinematics::forward::fk_json(&chain, &q);
            let _ = elude::model::urdf::inspect_str(text, "fuzz.urdf", root, tip).map(|r| r.to_string());
        }
    }
    loaded
}

#[test]
fn mutated_urdf_never_panics() {
    let mut panics = Vec::new();
    let mut total = 0;
    let mut loaded = 0;
    let sources = sources();
    // At least 6000 documents whether or not the shared URDFs are present.
    let per_source = ITERATIONS_PER_SOURCE.max(6000usize.div_ceil(sources.len()));
    for (k, (name, text, tip)) in sources.iter().enumerate() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0000 + k as u64);
        for it in 0..per_source {
            let rounds = rng.random_range(1..=3);
            let mut m = text.clone();
            for _ in 0..rounds {
                m = mutate(&m, &mut rng);
            }
            total += 1;
            match catch_unwind(AssertUnwindSafe(|| exercise(&m, tip))) {
                Ok(l) => loaded += l.min(1),
                Err(_) => panics.push(format!("{name}, iteration {it}")),
            }
        }
    }
    eprintln!("urdf_fuzz: {total} mutated documents, {loaded} still loaded, {} panics", panics.len());
    assert!(total >= 4000, "too few cases: {total}");
    assert!(panics.is_empty(), "load_str panicked on: {}", panics.join("; "));
}

#[test]
fn unmodified_sources_load() {
    for (name, text, tip) in sources() {
        assert!(exercise(&text, tip) >= 1, "{name} does not load with tip '{tip}'");
    }
}
