"""The command line's arguments: one builder per command, the shared options, and ``--help``'s text."""

from __future__ import annotations

import argparse
import sys
from typing import Any, NoReturn

from ...core.errors import EXIT_CODES
from ...core.options import Load, MdlShader, Override, Purpose
from ...core.version import __version__
from .materials import cmd_finishes, cmd_material, cmd_predict, cmd_swatch
from .models import cmd_eval, cmd_train
from .scenes import cmd_apply, cmd_assign, cmd_batch, cmd_preview, cmd_validate
from .service import cmd_lookdev, cmd_serve


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"Error: {message} (try '{self.prog} --help')\n")
        raise SystemExit(2)


def _common(p: argparse.ArgumentParser, predictor: bool = True) -> None:
    p.add_argument("--json", action="store_true", help="print machine-readable JSON on stdout")
    if predictor:
        p.add_argument(
            "--predictor",
            default=None,
            help="text->material predictor: learned (default), paper, retrieval, or learned:MODEL_DIR",
        )
        p.add_argument(
            "--chroma-url",
            default=None,
            metavar="URL",
            help="use a Chroma server (http://HOST:PORT) instead of the embedded cache (env USD_TEXT2MAT_CHROMA_URL)",
        )


def _authoring(p: argparse.ArgumentParser) -> None:
    p.add_argument("-o", "--output", required=True, metavar="OUT.usda", help="layer to write (never an input)")
    p.add_argument(
        "--mdl",
        choices=[m.value for m in MdlShader],
        default=MdlShader.OMNI_SURFACE.value,
        help="Omniverse MDL material for outputs:mdl:surface (default OmniSurface)",
    )
    p.add_argument(
        "--mdl-dir",
        metavar="DIR",
        help="also write one standalone .mdl module per look into DIR and point the MDL shaders at them",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace MDL modules already in --mdl-dir, and an output that is another stage's looks layer",
    )


def _purpose_option(p: argparse.ArgumentParser, text: str = "binding purpose (default all)") -> None:
    p.add_argument("--purpose", choices=[x.value for x in Purpose], default=Purpose.ALL.value, help=text)


def _override_option(p: argparse.ArgumentParser, text: str) -> None:
    p.add_argument("--override", choices=[x.value for x in Override], default=Override.MAIN.value, help=text)


def _looks_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--looks", metavar="PRIM_PATH", help="scope for the new materials (default /<defaultPrim>/Looks)")


def _size_option(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--size", default="1024x768", metavar="WxH", help=f"{what} size (default 1024x768)")


Subparsers = Any  # argparse's _SubParsersAction is private: typed loosely on purpose


def _add_predict(sub: Subparsers) -> None:
    p = sub.add_parser(
        "predict",
        help="print material parameters for prompts",
        description="Predict physically based parameters for each PROMPT.",
    )
    p.add_argument("prompts", nargs="+", metavar="PROMPT")
    p.add_argument("--explain", action="store_true", help="show which knowledge entries produced each value")
    _common(p)
    p.set_defaults(func=cmd_predict)


def _add_material(sub: Subparsers) -> None:
    p = sub.add_parser(
        "material",
        help="write a stage of looks, one per prompt",
        description="Write a new stage holding one UsdShade Material per PROMPT under /World/Looks.",
    )
    p.add_argument("prompts", nargs="+", metavar="PROMPT")
    p.add_argument(
        "--mtlx",
        metavar="DIR",
        help="also write each look's OpenPBR shader as DIR/<Look>.mtlx (validated by MaterialX; needs materialx)",
    )
    _authoring(p)
    _common(p)
    p.set_defaults(func=cmd_material)


def _add_assign(sub: Subparsers) -> None:
    p = sub.add_parser(
        "assign",
        help="bind looks to named prims (non-destructive layer)",
        description="Bind a look per PROMPT to each PRIM_PATH, in a new layer that sublayers STAGE.",
    )
    p.add_argument("stage", metavar="STAGE")
    p.add_argument(
        "--assign",
        action="append",
        required=True,
        metavar="PRIM_PATH=PROMPT",
        help="bind PROMPT's look to PRIM_PATH (repeatable)",
    )
    _purpose_option(p)
    _override_option(
        p, "a look for a whole object: its main surface, keeping parts with their own looks (main), or all parts"
    )
    _looks_option(p)
    _authoring(p)
    _common(p)
    p.set_defaults(func=cmd_assign)


def _add_validate(sub: Subparsers) -> None:
    p = sub.add_parser(
        "validate",
        help="run UsdValidation, ignoring known usd-core noise",
        description="Validate STAGE with UsdValidation; exit 8 when it has real errors.",
    )
    p.add_argument("stage", metavar="STAGE")
    p.add_argument("--strict", action="store_true", help="treat warnings (and physics 'check' findings) as problems")
    p.add_argument(
        "--layer",
        nargs="?",
        const="",
        metavar="LAYER",
        help="count only findings at prims and properties LAYER authors (bare --layer: STAGE's own root layer, "
        + "e.g. the looks layer apply wrote); the rest of the stage's findings are listed, not counted",
    )
    p.add_argument(
        "--physics",
        action="store_true",
        help="also lint every UsdPreviewSurface / OpenPBR material for physically implausible values (albedo, "
        + "metal F0, IOR, transmission, subsurface units...), each with the expected range and its source",
    )
    _common(p, predictor=False)
    p.set_defaults(func=cmd_validate)


def _add_apply(sub: Subparsers) -> None:
    p = sub.add_parser(
        "apply",
        help="describe a scene in prose; bind looks to the objects it names",
        description="Parse a scene paragraph, match each described object to prims of STAGE, and "
        + "bind one look per distinct material, in a new layer that sublayers STAGE.",
    )
    p.add_argument("stage", metavar="STAGE")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--text", metavar="TEXT", help="the scene description")
    src.add_argument("--text-file", metavar="FILE", help="read the description from a UTF-8 file (at most 2 MiB)")
    p.add_argument("--assign", action="append", metavar="PRIM_PATH=PROMPT", help="explicit extra binding (repeatable)")
    p.add_argument("--report", metavar="REPORT.json", help="write every decision as JSON")
    p.add_argument("--dry-run", action="store_true", help="decide and report, write no layer")
    p.add_argument(
        "--variants",
        type=int,
        default=0,
        metavar="K",
        help="offer the K best candidate looks per bound object (2-16) in a 'usd_text2mat_look' variant set "
        + "on a switch material (instancing is kept)",
    )
    _override_option(
        p,
        "a look for a whole object: restyle its main surface and keep parts with their own looks (main, "
        + "default), or restyle every part (all)",
    )
    _looks_option(p)
    p.add_argument(
        "--load",
        choices=[x.value for x in Load],
        default=Load.ALL.value,
        help="load payloads (default all); none matches outside them",
    )
    _purpose_option(p)
    p.add_argument(
        "--root",
        action="append",
        default=[],
        metavar="DIR",
        help="confine the run to DIR (repeatable): every file the stage composes and every output must lie inside "
        + "(the service's --root check), else exit 4 before USD reads anything",
    )
    p.add_argument("--preview", metavar="OUT.png", help="render the result to a PNG (needs EGL)")
    p.add_argument("--before-after", action="store_true", help="with --preview: unshaded and shaded side by side")
    _size_option(p, "preview")
    p.add_argument(
        "--html",
        metavar="REPORT.html",
        help="write a self-contained HTML review page (before/after preview, bindings with swatches, unmatched "
        + "mentions and reasons; opens offline)",
    )
    _authoring(p)
    _common(p)
    p.set_defaults(func=cmd_apply)


def _add_preview(sub: Subparsers) -> None:
    p = sub.add_parser(
        "preview",
        help="render a stage to a PNG (pyrender, headless EGL)",
        description="Render STAGE (payloads loaded, instances expanded) to OUT.png.",
    )
    p.add_argument("stage", metavar="STAGE")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png")
    _size_option(p, "image")
    p.add_argument(
        "--camera",
        metavar="PRIM|frame",
        help="a UsdGeom.Camera to render from, or 'frame' to frame the whole stage (default: the stage's render "
        + "settings camera or first camera, else frame)",
    )
    _purpose_option(p, "material purpose")
    _common(p, predictor=False)
    p.set_defaults(func=cmd_preview)


def _add_swatch(sub: Subparsers) -> None:
    p = sub.add_parser("swatch", help="render a labelled sheet of material balls, one per prompt")
    p.add_argument("prompts", nargs="+", metavar="PROMPT")
    p.add_argument("-o", "--output", required=True, metavar="SHEET.png")
    p.add_argument("--columns", type=int, default=4, help="balls per row (default 4)")
    p.add_argument(
        "--renderer",
        choices=["auto", "ball", "gl"],
        default="auto",
        help="ball: our material-ball renderer (torch; shows coat, fuzz, anisotropy...); gl: pyrender; "
        + "auto (default): ball when torch is installed",
    )
    _common(p)
    p.set_defaults(func=cmd_swatch)


def _add_serve(sub: Subparsers) -> None:
    p = sub.add_parser(
        "serve",
        help="run a local HTTP material service (FastAPI) for DCC and engine plug-ins",
        description="Serve /v1/health, /v1/predict, /v1/looks and /v1/apply as JSON (OpenAPI at /docs). "
        + "Loopback only unless a token is set; stages and outputs only inside --root folders. "
        + "Plug-ins call it with usd_text2mat.app.client (standard library only). See docs/serve.md.",
    )
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8765, help="port (default 8765; 0 picks a free one)")
    p.add_argument("--root", action="append", metavar="DIR", help="folder stages and outputs may be in (repeatable)")
    p.add_argument(
        "--token", help="require 'Authorization: Bearer TOKEN' (env USD_TEXT2MAT_TOKEN); needed off loopback"
    )
    p.add_argument("--workers", type=int, default=2, help="requests computed at once (default 2)")
    p.add_argument("--queue", type=int, default=64, help="requests that may wait; more get 503 (default 64)")
    p.add_argument("--timeout", type=float, default=120.0, help="seconds per request before 504 (default 120)")
    p.add_argument(
        "--header-timeout",
        type=float,
        default=10.0,
        help="seconds a connection has to send its request head before 408 (default 10)",
    )
    p.add_argument("--predictor", default=None, help="default predictor: learned (default), paper, retrieval")
    _common(p, predictor=False)
    p.set_defaults(func=cmd_serve)


def _add_lookdev(sub: Subparsers) -> None:
    p = sub.add_parser(
        "lookdev",
        help="open a stage in the live lookdev page: click an object, type what it is made of, see it lit",
        description="Start the material service on loopback for STAGE and print the lookdev page's address "
        + "(three.js in the browser, served from the package; no network needed). Save writes a looks layer "
        + "beside the stage (docs/lookdev.md).",
    )
    p.add_argument("stage", metavar="STAGE")
    p.add_argument(
        "--root", action="append", metavar="DIR", help="folders the page may read and write (default: the stage's)"
    )
    p.add_argument("--port", type=int, default=8765, help="port (default 8765; 0 picks a free one)")
    p.add_argument("--open", action="store_true", help="open the page in the default browser")
    p.add_argument(
        "--predictor", default=None, help="predictor for the live looks: learned (default), paper, retrieval"
    )
    p.add_argument(
        "--token",
        help="require the token (env USD_TEXT2MAT_TOKEN): the browser asks for it once - any user name, the token "
        + "as the password - and the API takes it as 'Authorization: Bearer TOKEN'; never in a URL",
    )
    _common(p, predictor=False)
    p.set_defaults(func=cmd_lookdev)


def _add_finishes(sub: Subparsers) -> None:
    p = sub.add_parser("finishes", help="list the finish adjectives and what each does")
    p.add_argument("--markdown", action="store_true", help="print a Markdown table")
    _common(p, predictor=False)
    p.set_defaults(func=cmd_finishes)


def _add_batch(sub: Subparsers) -> None:
    p = sub.add_parser(
        "batch",
        help="run many apply jobs from a manifest (process pool or Dask)",
        description="Run the apply jobs listed in MANIFEST (JSON or CSV: stage, text|text_file, output, "
        + "optional report, assign, predictor, variants) in parallel. A failed job is reported and the others "
        + "go on; exit 12 when any failed.",
    )
    p.add_argument("manifest", metavar="MANIFEST")
    p.add_argument("--jobs", type=int, default=None, help="local worker processes (default: CPU count)")
    p.add_argument("--dask", metavar="SCHEDULER_ADDRESS", help="run on a Dask distributed scheduler instead")
    _common(p, predictor=False)
    p.set_defaults(func=cmd_batch)


def _add_train(sub: Subparsers) -> None:
    p = sub.add_parser(
        "train",
        help="train the learned model from scratch (needs torch)",
        description="Train the text->BRDF autoencoder (semi-supervised, then unsupervised) and write "
        + "model.safetensors + config.json into OUT_DIR; or, with --config tower, the material image tower the "
        + "paper configuration's image terms use (tower.safetensors + tower.json). The shipped models are "
        + "'train -o DIR --config {default,paper} --seed 2' and 'train -o DIR --config tower --seed 0'.",
    )
    p.add_argument("-o", "--output", required=True, metavar="OUT_DIR", help="folder for the model files")
    p.add_argument(
        "--config",
        default="default",
        choices=["default", "paper", "tower"],
        help="training configuration: default, paper, or tower (the material image tower)",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--scale", type=float, default=1.0, help="scale steps and data (0.01 = smoke run)")
    p.add_argument("--encoder", metavar="SPEC", help="text encoder: minilm (default) or clip:DIR (a local CLIP folder)")
    _common(p, predictor=False)
    p.set_defaults(func=cmd_train)


def _add_eval(sub: Subparsers) -> None:
    p = sub.add_parser(
        "eval",
        help="evaluate predictors on held-out words and materials",
        description="Compare retrieval and the learned models on nouns and adjectives held out of training.",
    )
    p.add_argument(
        "--models",
        nargs="+",
        default=["paper", "default"],
        metavar="MODEL",
        help="learned models to evaluate: shipped names or folders (default: paper default)",
    )
    p.add_argument(
        "--part",
        choices=["validation", "test"],
        default="validation",
        help="held-out words to score on: validation (every choice is made on it; default) or test (report once)",
    )
    p.add_argument("-o", "--output", metavar="REPORT.json", help="also write the full report")
    p.add_argument(
        "--tower",
        nargs="?",
        const="shipped",
        metavar="DIR",
        help="score the material image tower instead (zero-shot naming of held-out materials, metalness and "
        + "roughness probes; default: the shipped one)",
    )
    _common(p, predictor=False)
    p.set_defaults(func=cmd_eval)


#: One builder per command, in the order ``--help`` lists them.
COMMANDS = (
    _add_predict,
    _add_material,
    _add_assign,
    _add_validate,
    _add_apply,
    _add_preview,
    _add_swatch,
    _add_serve,
    _add_lookdev,
    _add_finishes,
    _add_batch,
    _add_train,
    _add_eval,
)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="usd-text2mat",
        description="Turn plain-language material descriptions into physically based UsdShade materials.",
        epilog="Exit codes: " + ", ".join(f"{v} {k}" for k, v in EXIT_CODES.items()),
    )
    parser.add_argument("--version", action="version", version=f"usd_text2mat {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks for errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for add in COMMANDS:
        add(sub)
    return parser
