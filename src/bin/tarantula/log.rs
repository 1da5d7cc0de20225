//! `tarantula log`: ROS 2 bags (MCAP, SQLite `.db3`, or a rosbag2 folder) in: what they hold,
//! and a topic as one of the toolkit's tables.

use anyhow::Result;
use clap::{Parser, Subcommand, ValueEnum};
use tarantula::cli::{load_model, usage};
use tarantula::io::{TableWriter, byte_progress};
use tarantula::log::Bag;
use tarantula::log::table::{self, JointNames, Options, TimeSource};

/// ROS 2 bags: what a bag holds, and a topic exported as a table.
#[derive(Parser)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Files, storage, chunk compression, time range, and per topic its type and count.
    Info(InfoArgs),
    /// One topic as a table: JointState -> joint table, poses and /tf -> pose table, any
    /// other type -> its numeric fields.
    Export(ExportArgs),
}

/// What a bag holds, as `ros2 bag info` tells it (the whole bag is read: a file cut off is
/// told as such).
#[derive(Parser)]
struct InfoArgs {
    /// The bag: an MCAP file, a .db3 file, or a rosbag2 folder.
    bag: String,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Export one topic of a bag as a table, `t_s` first (the header stamp, or the log time).
///
/// `sensor_msgs/msg/JointState` gives a joint table of the model (`-m`): every joint as
/// `<leg>.<joint>_<unit>` (deg, m), each row the state after its message (a joint the message
/// does not name keeps its value; rows start once every independent joint has one; a dependent
/// joint never named follows the model's constraints). Names are the model's `leg.joint`,
/// `leg_joint` (what `model urdf` writes), a URDF's own, or a --map file's.
/// `geometry_msgs/msg/PoseStamped`, `PoseWithCovarianceStamped`, `TransformStamped`,
/// `nav_msgs/msg/Odometry` and `tf2_msgs/msg/TFMessage` (one --parent -> --child pair, or the
/// tree chained with --chain) give a pose table `t_s,x_m,y_m,z_m,qw,qx,qy,qz`. Any other type
/// gives its numeric fields, decoded from the definitions the bag carries. A file cut off
/// before its end exports the messages before the cut, with a warning.
#[derive(Parser)]
struct ExportArgs {
    /// The bag: an MCAP file, a .db3 file, or a rosbag2 folder.
    bag: String,
    /// The topic to export.
    #[arg(long, short)]
    topic: String,
    /// Output table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Robot model (JSON or URDF) naming the joints of a JointState topic (default: none; a
    /// JointState topic needs one).
    #[arg(long, short)]
    model: Option<String>,
    /// URDF only: the links that end the legs, comma-separated (default: every leaf link).
    #[arg(long, value_name = "LINKS", requires = "model")]
    tool_links: Option<String>,
    /// Joint map (`{"format": "tarantula-joint-map/1", "joints": {"<bag name>": "<leg>.<joint>"}}`)
    /// for names the model does not have (default: the model's names only).
    #[arg(long, value_name = "FILE", requires = "model")]
    map: Option<String>,
    /// Leave out the joints the model lacks (named in a warning) instead of stopping.
    #[arg(long)]
    ignore_unknown: bool,
    /// The message type to take when the topic carries several (`pkg/msg/Type`; default: the
    /// topic's one type).
    #[arg(long = "type", value_name = "TYPE")]
    type_name: Option<String>,
    /// Where t_s comes from (default: the header stamp when the type has one, else the log time).
    #[arg(long, value_enum)]
    time: Option<TimeArg>,
    /// Every numeric field as a column, whatever the type (no joint or pose table).
    #[arg(long)]
    flat: bool,
    /// TFMessage: the parent frame of the pair to export (default: the topic's one pair).
    #[arg(long, requires = "child")]
    parent: Option<String>,
    /// TFMessage: the child frame of the pair to export (default: the topic's one pair).
    #[arg(long, requires = "parent")]
    child: Option<String>,
    /// TFMessage: chain the tree's transforms (the topic's and /tf_static's, latest of each)
    /// from --parent to --child.
    #[arg(long, requires = "parent")]
    chain: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum TimeArg {
    /// The message's header stamp.
    Header,
    /// The time the recorder logged the message.
    Log,
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        Command::Info(a) => info(a),
        Command::Export(a) => export(a),
    }
}

fn warn(warnings: &[String]) {
    for w in warnings {
        eprintln!("tarantula: warning: {}", tarantula::error::one_line(w));
    }
}

fn info(args: InfoArgs) -> Result<()> {
    let bag = Bag::open(&args.bag)?;
    let bar = byte_progress(bag.size(), args.quiet, "log info");
    let info = tarantula::log::info::gather(&bag, &mut |b| bar.set_position(b))?;
    bar.finish_and_clear();
    warn(&info.warnings);
    print!("{}", tarantula::log::info::text(&bag, &info));
    Ok(())
}

fn export(args: ExportArgs) -> Result<()> {
    let joints = match &args.model {
        Some(path) => {
            let (model, _) = load_model(path, args.tool_links.as_deref())?;
            let urdf = path.to_ascii_lowercase().ends_with(".urdf");
            Some(JointNames::new(model, urdf, args.map.as_deref())?)
        }
        None => None,
    };
    if args.flat && joints.is_some() {
        return Err(usage("--flat writes the fields as they are: leave out -m"));
    }
    let bag = Bag::open(&args.bag)?;
    let options = Options {
        topic: args.topic,
        type_name: args.type_name,
        time: args.time.map(|t| match t {
            TimeArg::Header => TimeSource::Header,
            TimeArg::Log => TimeSource::Log,
        }),
        flat: args.flat,
        joints,
        ignore_unknown: args.ignore_unknown,
        parent: args.parent,
        child: args.child,
        chain: args.chain,
    };
    let out = TableWriter::create(args.output.as_deref())?;
    let bar = byte_progress(bag.size(), args.quiet, "log export");
    let warnings = table::export(&bag, &options, out, &mut |b| bar.set_position(b));
    bar.finish_and_clear();
    warn(&warnings?);
    Ok(())
}
