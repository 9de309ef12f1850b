"""The object and furniture vocabularies of the unseen test suites, copied from the paper.

Source: appendix "Evaluation Data Details", boxes "Unseen Object Types and Furniture Included in
Test Set" of the Self-CriTeach paper.  Order and spelling as printed; furniture names keep their
spaces here and become PDDL names with ``-`` (``pddl_name``).  The three object lists hold
318 entries (299 distinct words, some shared by two settings, e.g. "tray");
the three furniture lists 50 types.
"""

from __future__ import annotations

HOUSEHOLD_OBJECTS: tuple[str, ...] = (
    "shoebox", "book", "towel", "cushion", "pillow", "blanket", "toyblock", "jar", "canister",
    "bin", "basket", "tilepack", "box", "storagebox", "detergent", "soapbar", "tissuebox",
    "magazine", "photoalbum", "cuttingboard", "foodbox", "ricebag", "flourbag", "sugarbag",
    "spicejar", "candle", "cup", "plate", "pot", "pan", "tray", "bucket", "stepbox", "organizer",
    "toybox", "craftbox", "sewingbox", "pillowbox", "laundrybox", "clothbag", "storagecrate",
    "hamper", "cushionbox", "shelfbox", "matpack", "drivecase", "clipboard", "penbox", "pencilbox",
    "markerbox", "staplebox", "tape", "tapeholder", "calendar", "planner", "report", "documentbox",
    "letterbox", "envelopebox", "badgebox", "tagbox", "cardbox", "stampbox", "inkpad", "paperroll",
    "chartbook", "whiteboard", "pinboard", "notepad", "scrapbook", "catalog", "supplybox",
    "lunchbox", "laptopbox", "headsetcase", "monitorbox", "keyboardbox", "mousebox", "cablebox",
    "dockbox", "shoes", "slippers", "sandals", "boots", "books", "magazines", "notebooks",
    "comics", "albums", "photoalbums", "towels", "napkins", "blankets", "pillows", "cushions",
    "plates", "bowls", "cups", "glasses", "mugs", "cutlery", "forks", "spoons", "knives",
    "chopsticks", "spicejars", "condiments", "cerealboxes", "snackpacks", "bottles", "jars",
    "cans", "storagebins", "shoeboxes", "laundrybaskets", "soapbars", "detergents", "shampoos",
    "conditioners", "lotions", "toothbrushes", "toothpastes", "razors", "combs", "brushes", "hats",
    "scarves", "belts", "ties", "gloves",
)

FACTORY_OBJECTS: tuple[str, ...] = (
    "pallet", "crate", "ingot", "brick", "block", "mold", "drum", "barrel", "tray", "spool",
    "battery", "foam", "plate", "rod", "beam", "sheet", "coil", "carton", "gearbox", "motor",
    "casing", "bearingbox", "brickpack", "cablebox", "metalbox", "plasticbin", "boltpail",
    "nutbox", "washerbox", "pipebundle", "timber", "lumber", "steelbar", "rebar", "partbox",
    "panel", "duct", "filterbox", "container", "powderbag", "sack", "clampbox", "toolkit",
    "spacerblock", "fastenerbox", "weldrod", "fixture", "drillbox", "pallets", "crates", "bricks",
    "blocks", "beams", "pipes", "rods", "bars", "rebars", "sheets", "panels", "plates", "coils",
    "rolls", "cylinders", "drums", "barrels", "containers", "boxes", "cartons", "bolts", "nuts",
    "washers", "screws", "clamps", "wrenches", "spanners", "drills", "toolbits", "sockets",
    "filters", "gaskets", "valves", "hoses", "cables", "chains", "belts", "wheels", "gears",
    "motors", "casings", "bearings", "molds", "fixtures", "frames", "foampads", "straps", "seals",
    "packaging", "labels",
)

LAB_OBJECTS: tuple[str, ...] = (
    "rack", "cylinder", "labbox", "carton", "container", "samplebox", "tipbox", "cryobox", "pack",
    "dish", "slidebox", "capsule", "pouch", "filterbox", "tray", "case", "testbox", "bufferbox",
    "kit", "bag", "tubecrate", "platebox", "mediumbottle", "sealbag", "gelbox", "reagentbox",
    "chipbox", "cellbox", "rackbox", "capbox", "powderjar", "acidbottle", "solventcan",
    "stockbottle", "samplejar", "drybox", "packtube", "enzymebox", "coolerbox", "chemcart",
    "bottles", "beakers", "flasks", "cylinders", "vials", "tubes", "testtubes", "petri", "slides",
    "racks", "tipboxes", "cryoboxes", "samplebags", "pipettes", "pipettips", "dishes", "capsules",
    "ampoules", "filters", "funnels", "gloves", "masks", "goggles", "aprons", "coats", "notebooks",
    "pens", "labels", "markers", "tags", "trays", "cases", "carts", "stands", "supports", "boxes",
    "containers", "jars", "pouches", "packs", "media", "solutions", "buffers", "reagents", "kits",
    "cells", "chips", "plates", "serums", "enzymes",
)

HOUSEHOLD_FURNITURE: tuple[str, ...] = (
    "dining table", "coffee table", "side table", "console table", "end table", "bedside table",
    "kitchen table", "foldable table", "picnic table", "patio table", "round table",
    "square table", "rectangular table", "buffet table", "sofa table", "low table", "tea table",
    "serving table", "bench table", "counter table", "island table", "tv stand", "hall table",
    "display table", "exhibit table", "study desk", "writing desk", "computer desk",
    "standing desk", "reception desk", "conference table", "meeting table", "office table",
    "printer stand", "workstation", "drafting table", "blueprint table",
)

FACTORY_FURNITURE: tuple[str, ...] = (
    "workbench", "assembly table", "packing table", "utility table", "sorting table",
    "assembly bench", "grinding table",
)

LAB_FURNITURE: tuple[str, ...] = (
    "lab bench", "lab table", "specimen table", "experiment bench", "fume table",
    "inspection table",
)


def pddl_name(word: str) -> str:
    """A vocabulary entry as a PDDL object name: lower case, spaces become ``-``."""
    return "-".join(word.lower().split())
