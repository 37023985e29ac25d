#include "assets/demo/demo_scripts.h"

namespace ae::demo {
namespace {

Beat Speak(const char* text, float smile = 0.0f, float brow = 0.0f) {
  Beat b;
  b.kind = Beat::Kind::kSpeak;
  b.text = text;
  b.smile = smile;
  b.brow = brow;
  return b;
}

Beat Pause(double s, float smile = 0.0f, float brow = 0.0f) {
  Beat b;
  b.kind = Beat::Kind::kPause;
  b.seconds = s;
  b.smile = smile;
  b.brow = brow;
  return b;
}

Beat Laugh(double s) {
  Beat b;
  b.kind = Beat::Kind::kLaugh;
  b.seconds = s;
  return b;
}

Beat Silent(SilentMouth m, double s, float smile = 0.0f) {
  Beat b;
  b.kind = Beat::Kind::kSilentMouth;
  b.mouth = m;
  b.seconds = s;
  b.smile = smile;
  return b;
}

// Read speech: one utterance per sentence, 0.3 s apart (a short rest).
std::vector<Beat> Reading(const std::vector<const char*>& sentences) {
  std::vector<Beat> beats = {Pause(0.6)};
  for (const char* s : sentences) {
    beats.push_back(Speak(s));
    beats.push_back(Pause(0.3));
  }
  return beats;
}

}  // namespace

const std::vector<Script>& DemoScripts() {
  using M = SilentMouth;
  static const std::vector<Script> scripts = {
      {"amara", "descriptive", "en-us+f2", 150, 0xA3A4A001,
       Reading({
           "The morning market opens before the sun is up.",
           "Bakers pile warm bread beside baskets of plums, peppers and bright mangoes.",
           "A man with a battered blue bicycle brings fresh fish from the harbour,",
           "and people move between the stalls, sharing the news.",
           "By midday the square is full of music and the smell of coffee.",
           "When the evening breeze arrives, the sellers fold their umbrellas,",
           "sweep the paving stones and walk home beneath the lamps.",
       })},
      {"amara",
       "conversation",
       "en-us+f2",
       165,
       0xA3A4A002,
       {
           Pause(0.6, 0.3f),
           Speak("Oh, hi! It's so good to see you again.", 0.5f, 0.7f),
           Pause(0.4, 0.6f),
           Laugh(1.6),
           Pause(0.5, 0.3f),
           Speak("You will never believe what happened at the party.", 0.0f, 0.5f),
           Silent(M::kPress, 1.2),
           Speak("My brother baked a cake, but he forgot the sugar!", 0.4f),
           Laugh(2.0),
           Pause(0.6, 0.5f),
           Silent(M::kPucker, 0.9),
           Pause(0.4),
           Speak("Maybe next time we should buy one from the shop.", 0.0f, 0.4f),
           Pause(0.5),
           Silent(M::kFunnel, 0.8),
           Pause(0.4),
           Speak("Anyway, how have you been?", 0.3f, 0.6f),
           Pause(1.4, 0.4f),
           Speak("Really? That sounds amazing, tell me everything!", 0.5f, 0.6f),
           Laugh(1.3),
           Silent(M::kPress, 0.8, 0.3f),
           Pause(1.0, 0.3f),
       }},
      {"kenji", "descriptive", "en-us+m3", 150, 0x4B454E01,
       Reading({
           "Building a small wooden boat takes patience more than power.",
           "First you measure every plank and mark the curves with a flexible batten.",
           "Then you steam the boards until they bend without breaking,",
           "and clamp them firmly to the moulds.",
           "Each seam must be filled, sanded and painted twice,",
           "because even a tiny gap will let the water in.",
           "When the hull is finished, you fit the mast, thread the ropes through the pulleys",
           "and wait for a calm morning to launch her from the beach.",
       })},
      {"kenji",
       "conversation",
       "en-us+m3",
       165,
       0x4B454E02,
       {
           Pause(0.5),
           Speak("Well, that was a surprise.", 0.0f, 0.6f),
           Silent(M::kPress, 1.0),
           Speak("I thought the meeting would take five minutes, but it went on for two hours."),
           Laugh(1.4),
           Pause(0.6, 0.4f),
           Speak("Honestly, I'm happy with the plan.", 0.5f),
           Silent(M::kPucker, 1.0),
           Pause(0.4),
           Speak("Should we move the launch to Monday?", 0.0f, 0.7f),
           Pause(0.8, 0.3f),
           Silent(M::kFunnel, 0.7),
           Laugh(1.2),
           Pause(0.4, 0.3f),
           Speak("Perfect, I'll send the message tonight.", 0.4f),
           Pause(0.6),
           Speak("We could also ask Maria to help with the budget.", 0.0f, 0.4f),
           Silent(M::kPress, 0.9),
           Speak("Maybe that's the best way forward."),
           Pause(0.6, 0.0f, 0.5f),
           Laugh(1.5),
           Speak("Great, see you next week!", 0.6f, 0.5f),
           Pause(0.8, 0.3f),
       }},
      {"lukas", "descriptive", "en+m1", 150, 0x4C554B01,
       Reading({
           "Mountain weather can change within minutes.",
           "A bright blue sky above the summit may be replaced by thick fog, wind and freezing "
           "rain.",
           "Experienced walkers plan their routes carefully, pack warm layers and carry plenty "
           "of water.",
           "They watch the clouds building over the peaks, and turn back when the path becomes "
           "dangerous.",
           "The view from the top is beautiful, but the most important part of any climb",
           "is bringing everybody safely home before the light fades.",
       })},
      {"lukas",
       "conversation",
       "en+m1",
       165,
       0x4C554B02,
       {
           Pause(0.6),
           Speak("Hmm, let me think about that for a moment."),
           Silent(M::kPucker, 1.2),
           Speak("We could walk up the valley and camp by the lake.", 0.0f, 0.5f),
           Pause(0.5, 0.4f),
           Laugh(1.8),
           Speak("No, no, the bears won't bother us, I promise!", 0.5f, 0.6f),
           Silent(M::kPress, 1.0),
           Pause(0.5),
           Speak("Bring your warm boots, though."),
           Silent(M::kFunnel, 0.8),
           Pause(0.6, 0.4f),
           Speak("It's going to be brilliant.", 0.6f, 0.5f),
           Laugh(1.0),
           Pause(0.6, 0.3f),
           Speak("Remember the storm last summer? We were soaked for three days.", 0.3f, 0.5f),
           Laugh(1.6),
           Pause(0.5, 0.5f),
           Silent(M::kPucker, 0.9),
           Speak("But honestly, it was the best trip we ever made.", 0.4f),
           Pause(0.8, 0.3f),
       }},
  };
  return scripts;
}

}  // namespace ae::demo
