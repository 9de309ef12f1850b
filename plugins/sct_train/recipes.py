"""The recipes of the paper's tables (Tables 1-3): what each row trains on and how; and SCT+Critique, sct's
own: SCT evaluated with the tool loop."""

from __future__ import annotations

from sct_sdk.recipes import Recipe, Stage

SFT, CPO, LCCS, DPO = Stage("sft"), Stage("rl", "cpo"), Stage("rl", "lccs"), Stage("dpo")

PAPER_RECIPES = (
    Recipe("SCT", "Self-CriTeach: SFT on symbolic CoT, then constrained RL (CPO) with domain reward and cost",
           cot="symbolic", stages=(SFT, CPO), paper="SCT-4B"),
    Recipe("SCT_SFT", "ablation: SFT on symbolic CoT only", cot="symbolic", stages=(SFT,), paper="SCT_SFT-4B"),
    Recipe("SCT_CPO", "ablation: RL only, CPO on domain reward and cost from the base model",
           cot="symbolic", stages=(CPO,), paper="SCT_CPO-4B"),
    Recipe("SCT_DPO", "ablation: RL only, DPO on validated vs failed samples of the base model",
           cot="symbolic", stages=(DPO,), paper="SCT_DPO-4B"),
    Recipe("SCT_LCCS", "ablation: RL only, reward = longest contiguous common subsequence with the reference plan",
           cot="symbolic", stages=(LCCS,), paper="SCT_LCCS-4B"),
    Recipe("SCT_Symbol", "ablation: SFT then CPO on symbolic traces without CoT conversion (symbol-only)",
           cot="symbol-only", stages=(SFT, CPO), paper="SCT_Symbol-4B"),
    Recipe("Self-Distill", "baseline: SFT on CoT the base model writes itself for the certified plans",
           cot="llm", cot_author="base", stages=(SFT,), paper="Self-Distill"),
    Recipe("30B-Distill", "baseline: SFT on CoT a larger teacher model writes (config: teacher)",
           cot="llm", cot_author="teacher", stages=(SFT,), paper="30B-Distill"),
    Recipe("Prompt-CoT", "baseline: no training; the evaluation prompt asks for step-by-step state tracking",
           method="prompt-cot", paper="Prompt-CoT"),
    Recipe("Majority-Vote", "baseline: no training; k samples, the most frequent valid plan wins",
           method="majority-vote", paper="Majority Vote"),
    Recipe("SCT+Critique", "SCT's data and stages, evaluated with the tool-critique loop (the model may check "
                           "drafts with the task's validator, check_plan)",
           cot="symbolic", stages=(SFT, CPO), method="tool-critique"),
)
