"""usd_text2mat.text.tagger reproduces NLTK's averaged-perceptron tagger tag for tag, and splits sentences as NLTK's
Punkt does on scene paragraphs, without importing nltk."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile

from usd_text2mat.materials import knowledge
from usd_text2mat.text.tagger import sentence_spans, tagger

SENTENCES = [
    "The fridge is brushed steel and the kettle is polished copper.",
    "Make the bookshelf walnut, and paint the shutters olive green.",
    "A worn oak table with a matte finish stands near the 1960s lamp.",
    "Its lid and handle are iridescent; the teapot's body is glowing red glass.",
    "Chairs upholstered in velvet, 3 copper pots and pans, a stainless-steel sink!",
    "The bench is purpleheart - the tabletop is cerise.",
]


def test_tags_match_nltk() -> None:
    from nltk.tag.perceptron import PerceptronTagger  # the reference implementation (a dev dependency here)

    name = "averaged_perceptron_tagger_eng"
    ref = PerceptronTagger(load=False)
    with zipfile.ZipFile(knowledge.data_path(f"nltk_data/taggers/{name}.zip").open("rb")) as z:
        ref.decode_json_params(json.loads(z.read(f"{name}/{name}.{p}.json")) for p in ("weights", "tagdict", "classes"))
    texts = SENTENCES + [line for line in knowledge.data_path("mined_prompts.tsv").read_text().splitlines()[1:200]]
    for text in texts:
        toks = text.replace(",", " ,").replace(".", " .").split()
        assert tagger().tag(toks) == ref.tag(toks), text


def test_sentences_match_nltk_punkt() -> None:
    import nltk
    from nltk.tokenize import PunktTokenizer

    nltk.data.path.insert(0, str(knowledge.data_path("nltk_data")))
    ref = PunktTokenizer("english")
    text = " ".join(SENTENCES) + " Dr. Smith's lamp is brass. The U.S. flag is red. It is 2.5 m tall."
    assert list(sentence_spans(text)) == list(ref.span_tokenize(text))


def test_parsing_a_paragraph_imports_neither_nltk_nor_scipy() -> None:
    code = (
        "import sys; from usd_text2mat.text.paragraph import parse_text; "
        + "m = parse_text('The fridge is brushed steel. The pots are copper.').mentions; "
        + "print(len(m), 'nltk' in sys.modules, 'scipy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["2", "False", "False"]
