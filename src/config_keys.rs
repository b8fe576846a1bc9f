//! The documentation of a configuration's keys, in one place for the help text, `config.toml`
//! and docs/reference.md: each search lists its keys with what they mean, and the defaults are read
//! from its default configuration itself (as `config.toml` writes it), so that neither can
//! drift from the code. A `{key}` in a description names another key; the command layer
//! renders it as its flag.

use serde::de::DeserializeOwned;
use serde::Serialize;

/// One key: its name in `config.toml` and what it means.
pub(crate) type KeyDoc = (&'static str, &'static str);

/// The value of `key` in `config`, as `config.toml` writes it (strings without quotes); empty if
/// the configuration has no such key.
pub(crate) fn value<C: Serialize>(config: &C, key: &str) -> String {
    toml::Value::try_from(config)
        .ok()
        .and_then(|t| t.get(key).cloned())
        .map(|v| match v {
            toml::Value::String(s) => s,
            toml::Value::Float(f) => f.to_string(),
            other => other.to_string(),
        })
        .unwrap_or_default()
}

/// The description of `key` among `docs`, with its default from `defaults` and, where it
/// differs, its value in `preset` (named `preset_name`): `Initial step size … [default: 0.1]`.
pub(crate) fn help<C: Serialize>(
    docs: &[KeyDoc],
    key: &str,
    defaults: &C,
    preset: Option<(&str, &C)>,
) -> String {
    let doc = docs.iter().find(|(k, _)| *k == key).map_or("", |(_, d)| *d);
    let d = value(defaults, key);
    match preset.map(|(name, p)| (name, value(p, key))) {
        Some((name, p)) if p != d => format!("{doc} [default: {d}; {name}: {p}]"),
        _ => format!("{doc} [default: {d}]"),
    }
}

/// The keys of `docs` as a Markdown table: each key as `name` gives it (its flag, for the
/// reference tables of docs/reference.md), its default from `defaults`, its value in `preset` (a column named by the preset,
/// if any) and what it means (`{key}`s named by `name` too).
pub(crate) fn table<C: Serialize>(
    docs: &[KeyDoc],
    defaults: &C,
    preset: Option<(&str, &C)>,
    name: &dyn Fn(&str) -> String,
) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let mut t = match preset {
        Some((p, _)) => format!("| flag | default | {p} | meaning |\n|---|---|---|---|\n"),
        None => "| flag | default | meaning |\n|---|---|---|\n".to_string(),
    };
    for (key, doc) in docs {
        let doc = cell(&crate::error::render_keys(doc, name));
        let d = value(defaults, key);
        match preset {
            Some((_, p)) => {
                let v = value(p, key);
                let v = if v == d {
                    "same".to_string()
                } else {
                    format!("`{v}`")
                };
                t.push_str(&format!("| `{}` | `{d}` | {v} | {doc} |\n", name(key)));
            }
            None => t.push_str(&format!("| `{}` | `{d}` | {doc} |\n", name(key))),
        }
    }
    t
}

/// `base` with the values of `keys` (each named as `config.toml` names it) put in: the way a
/// program, rather than the command line, gives a configuration. `Err` is one line naming the
/// key: an unknown key (with the known ones), or a value of the wrong type.
pub(crate) fn overlay<C: Serialize + DeserializeOwned>(
    base: &C,
    keys: &serde_json::Map<String, serde_json::Value>,
) -> Result<C, String> {
    let mut v = serde_json::to_value(base).map_err(|e| e.to_string())?;
    let Some(table) = v.as_object_mut() else {
        return Err("the configuration is not a table of keys".into());
    };
    for (k, x) in keys {
        if !table.contains_key(k) {
            let known: Vec<&str> = table.keys().map(String::as_str).collect();
            return Err(format!(
                "unknown key '{k}' (expected one of {})",
                known.join(", ")
            ));
        }
        table.insert(k.clone(), x.clone());
    }
    serde_path_to_error::deserialize(v).map_err(|e| match e.path().to_string() {
        p if p == "." => e.inner().to_string(),
        p => format!("{p}: {}", e.inner()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Cfg {
        sigma0: f64,
        restarts: String,
        max_evaluations: u64,
    }

    #[test]
    fn help_reads_the_defaults_from_the_configuration() {
        let docs: &[KeyDoc] = &[("sigma0", "Initial step size"), ("restarts", "Restarts")];
        let d = Cfg {
            sigma0: 0.1,
            restarts: "bipop".into(),
            max_evaluations: 40000,
        };
        let r = Cfg {
            sigma0: 0.1,
            restarts: "none".into(),
            max_evaluations: 0,
        };
        assert_eq!(value(&d, "max_evaluations"), "40000");
        assert_eq!(value(&d, "frob"), "");
        assert_eq!(
            help(docs, "sigma0", &d, Some(("published", &r))),
            "Initial step size [default: 0.1]"
        );
        assert_eq!(
            help(docs, "restarts", &d, Some(("published", &r))),
            "Restarts [default: bipop; published: none]"
        );
        let flag = |k: &str| format!("--{}", k.replace('_', "-"));
        assert_eq!(
            table(docs, &d, Some(("published", &r)), &flag),
            "| flag | default | published | meaning |\n|---|---|---|---|\n\
             | `--sigma0` | `0.1` | same | Initial step size |\n\
             | `--restarts` | `bipop` | `none` | Restarts |\n"
        );
        let docs: &[KeyDoc] = &[("sigma0", "Step of |X|, see {restarts}")];
        assert_eq!(
            table(docs, &d, None, &flag),
            "| flag | default | meaning |\n|---|---|---|\n\
             | `--sigma0` | `0.1` | Step of \\|X\\|, see --restarts |\n"
        );
    }
}
