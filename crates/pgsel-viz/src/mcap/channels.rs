//! The MCAP writer with pgsel's channels: Foxglove schemas (protobuf) and `pgsel.Sample`
//! (JSON).
use std::collections::BTreeMap;
use std::io::{Seek, Write};

use foxglove::messages::{
    FrameTransform, FrameTransforms, SceneEntity, SceneEntityDeletion, SceneUpdate,
};
use foxglove::Encode;
use pgsel_core::grasp::{RankReport, Scene};
use pgsel_core::model::Data;
use pgsel_core::spatial::Se3;

use super::entities::{link_frame, transform};
use super::series::{sample_schema, SAMPLE_SCHEMA_NAME};
use super::types::{write_err, McapError, McapOptions, Recording, WORLD_FRAME};

#[derive(Clone, Copy)]
pub(super) enum Topic {
    Tf,
    Robot,
    Obstacles,
    Object,
    Grasp,
    Series,
}

/// The writer with its channels.
pub(super) struct Channels<W: Write + Seek> {
    w: mcap::Writer<W>,
    ids: [u16; 6],
    seq: [u32; 6],
}

impl<W: Write + Seek> Channels<W> {
    pub(super) fn new(out: W) -> Result<Self, McapError> {
        let mut w = mcap::WriteOptions::new()
            .library(format!("pgsel {}", env!("CARGO_PKG_VERSION")))
            .profile("")
            .compression(Some(mcap::Compression::Zstd))
            .create(out)
            .map_err(write_err)?;
        let proto = |w: &mut mcap::Writer<W>, schema: Option<foxglove::Schema>| {
            let s = schema.ok_or_else(|| write_err("a Foxglove schema has no descriptor"))?;
            w.add_schema(&s.name, &s.encoding, &s.data)
                .map_err(write_err)
        };
        let tf = proto(&mut w, FrameTransforms::get_schema())?;
        let su = proto(&mut w, SceneUpdate::get_schema())?;
        let sample = serde_json::to_vec(&sample_schema()).map_err(write_err)?;
        let js = w
            .add_schema(SAMPLE_SCHEMA_NAME, "jsonschema", &sample)
            .map_err(write_err)?;
        let none = BTreeMap::new();
        let ch = |w: &mut mcap::Writer<W>, schema: u16, topic: &str, enc: &str| {
            w.add_channel(schema, topic, enc, &none).map_err(write_err)
        };
        let ids = [
            ch(&mut w, tf, "/tf", "protobuf")?,
            ch(&mut w, su, "/pgsel/robot", "protobuf")?,
            ch(&mut w, su, "/pgsel/obstacles", "protobuf")?,
            ch(&mut w, su, "/pgsel/object", "protobuf")?,
            ch(&mut w, su, "/pgsel/grasp", "protobuf")?,
            ch(&mut w, js, "/pgsel/series", "json")?,
        ];
        Ok(Self {
            w,
            ids,
            seq: [0; 6],
        })
    }

    pub(super) fn raw(&mut self, topic: Topic, ns: u64, data: &[u8]) -> Result<(), McapError> {
        let i = topic as usize;
        self.seq[i] += 1;
        self.w
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: self.ids[i],
                    sequence: self.seq[i],
                    log_time: ns,
                    publish_time: ns,
                },
                data,
            )
            .map_err(write_err)
    }

    pub(super) fn write_proto<M: Encode>(
        &mut self,
        topic: Topic,
        ns: u64,
        m: &M,
    ) -> Result<(), McapError> {
        let mut buf = Vec::with_capacity(m.encoded_len().unwrap_or(256));
        m.encode(&mut buf).map_err(write_err)?;
        self.raw(topic, ns, &buf)
    }

    pub(super) fn json(
        &mut self,
        topic: Topic,
        ns: u64,
        v: &serde_json::Value,
    ) -> Result<(), McapError> {
        let data = serde_json::to_vec(v).map_err(write_err)?;
        self.raw(topic, ns, &data)
    }

    pub(super) fn scene_update(
        &mut self,
        topic: Topic,
        ns: u64,
        deletions: Vec<SceneEntityDeletion>,
        entities: Vec<SceneEntity>,
    ) -> Result<(), McapError> {
        self.write_proto(
            topic,
            ns,
            &SceneUpdate {
                deletions,
                entities,
            },
        )
    }

    pub(super) fn transforms(
        &mut self,
        ns: u64,
        model: &pgsel_core::Model,
        data: &Data,
        tcp: &Se3,
        object: &Se3,
    ) -> Result<(), McapError> {
        let mut transforms: Vec<FrameTransform> = model
            .links
            .iter()
            .map(|l| transform(ns, WORLD_FRAME, &link_frame(&l.name), &data.omf[l.frame]))
            .collect();
        transforms.push(transform(ns, WORLD_FRAME, "tcp", tcp));
        transforms.push(transform(ns, WORLD_FRAME, "object", object));
        self.write_proto(Topic::Tf, ns, &FrameTransforms { transforms })
    }

    /// Metadata (the run and each window), attachments, the summary.
    pub(super) fn finish(
        mut self,
        scene: &Scene,
        report: &RankReport,
        options: &McapOptions,
        rec: &Recording,
    ) -> Result<(), McapError> {
        let mut run = BTreeMap::new();
        run.insert("pgsel_version".into(), report.version.clone());
        run.insert("scene".into(), scene.source.file.display().to_string());
        run.insert("scene_sha256".into(), report.scene_sha256.clone());
        run.insert(
            "best".into(),
            report
                .best
                .map_or_else(String::new, |b| report.grasps[b].id.clone()),
        );
        run.insert("fixed_frame".into(), WORLD_FRAME.into());
        run.insert(
            "grasps".into(),
            rec.windows
                .iter()
                .map(|w| w.id.as_str())
                .collect::<Vec<_>>()
                .join(","),
        );
        self.w
            .write_metadata(&mcap::records::Metadata {
                name: "pgsel".into(),
                metadata: run,
            })
            .map_err(write_err)?;
        for win in &rec.windows {
            let g = &report.grasps[win.grasp];
            let mut m = BTreeMap::new();
            m.insert("id".into(), g.id.clone());
            m.insert("index".into(), g.index.to_string());
            m.insert(
                "rank".into(),
                g.rank.map_or_else(String::new, |r| r.to_string()),
            );
            m.insert(
                "score".into(),
                g.score.map_or_else(String::new, |s| format!("{s}")),
            );
            m.insert("feasible".into(), g.feasible.to_string());
            m.insert(
                "reason".into(),
                g.reason
                    .as_ref()
                    .map_or_else(String::new, |r| r.message.clone()),
            );
            m.insert("start_ns".into(), win.start_ns.to_string());
            m.insert("end_ns".into(), win.end_ns.to_string());
            m.insert("samples".into(), win.samples.to_string());
            self.w
                .write_metadata(&mcap::records::Metadata {
                    name: "pgsel.window".into(),
                    metadata: m,
                })
                .map_err(write_err)?;
        }
        for a in &options.attachments {
            self.w
                .attach(&mcap::Attachment {
                    log_time: 0,
                    create_time: 0,
                    name: a.name.clone(),
                    media_type: a.media_type.clone(),
                    data: std::borrow::Cow::Borrowed(&a.data),
                })
                .map_err(write_err)?;
        }
        self.w.finish().map_err(write_err)?;
        Ok(())
    }
}
